#include <autopose/common/default_template.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/mesh_validation.h>

#include <fstream>

namespace autopose {

std::string
defaultTemplatePath ()
{
  return "/usr/share/assimp/models/Collada/human.zae";
}

TriangleMesh
loadDefaultTemplate ()
{
  const std::string path = defaultTemplatePath ();
  if (!std::ifstream (path).good ())
    throw FileError ("the default template '" + path + "' is missing: install the Debian package "
                     "assimp-testmodels (sudo apt-get install assimp-testmodels, or scripts/install_deps.sh), "
                     "or give a template mesh");
  MeshLoadOptions options;
  options.mesh_name = defaultTemplateMeshName ();
  // Exact welding: the file splits vertices at UV seams with bit-identical positions.
  TriangleMesh mesh = loadMesh (path, options);
  requireTemplateMesh (mesh, path + " (mesh " + options.mesh_name + ")");
  return mesh;
}

} // namespace autopose
