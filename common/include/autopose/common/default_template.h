#pragma once

#include <autopose/common/triangle_mesh.h>

#include <string>

namespace autopose {

/** \brief Where the default template lives: the MakeHuman base mesh of Debian's
  * assimp-testmodels package (/usr/share/assimp/models/Collada/human.zae). */
std::string
defaultTemplatePath ();

/** \brief Name of the body mesh inside the default template file (the other mesh is the eyes). */
inline const char*
defaultTemplateMeshName ()
{
  return "human-baseMesh";
}

/** \brief Loads, welds (13,380 vertices) and validates the default template; its faces are
  * triangulated quads. Y is up, metres, about 1.66 m tall, A-pose.
  * \throws FileError when the package is not installed (says which package to install)
  */
TriangleMesh
loadDefaultTemplate ();

} // namespace autopose
