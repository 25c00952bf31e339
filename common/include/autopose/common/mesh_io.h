#pragma once

#include <autopose/common/triangle_mesh.h>

#include <string>
#include <vector>

namespace autopose {

/** \brief Options for loadMesh. \ingroup common */
struct MeshLoadOptions
{
  /** Scene formats (Collada, glTF) may hold several meshes: load only the one of this name.
    * Empty: merge all meshes of the file. */
  std::string mesh_name;
  /** Weld vertices closer than this (input units). 0 welds exactly equal positions only,
    * which is what splits at UV or normal seams need. */
  double weld_tolerance = 0.0;
};

/** \brief Loads a triangle mesh from PLY, OBJ, OFF, STL, VTK, Collada (.dae, .zae) or glTF
  * (.gltf, .glb); polygons are triangulated and duplicate vertices welded by position.
  * No validity check is made here (see validateMesh / requireTemplateMesh).
  * \param[in] path the file
  * \param[in] options sub-mesh selection and welding
  * \return the mesh
  * \throws FileError naming the file when it is missing, unreadable, of an unknown extension,
  *         truncated, or holds no triangles
  */
TriangleMesh
loadMesh (const std::string& path, const MeshLoadOptions& options = MeshLoadOptions ());

/** \brief Writes a mesh as binary PLY (or ASCII with binary = false). The file is written to a
  * temporary name beside it and renamed, so it is written whole or not at all.
  * \throws FileError naming the file on failure
  */
void
saveMeshPLY (const std::string& path, const TriangleMesh& mesh, bool binary = true);

/** \brief One per-vertex value written as a PLY vertex property beside x y z (e.g. autopose_pose's
  * "supported": 1 where a scan point supports the posed vertex). */
struct PlyVertexProperty
{
  std::string name;        ///< property name (letters, digits, '_')
  Eigen::VectorXd values;  ///< one per vertex
  bool as_uchar = false;   ///< written as uchar (values rounded, clamped to 0..255), else as float
};

/** \brief As saveMeshPLY (binary, whole or not at all), with extra vertex properties. PCL's own PLY
  * writer drops fields it does not know; its reader (pcl_viewer, pcl::io::loadPLYFile) and Assimp
  * read the file, the former with the properties as cloud fields.
  * \throws InputError when a property has the wrong length or name; FileError naming the file */
void
saveMeshPLYWithVertexProperties (const std::string& path, const TriangleMesh& mesh,
                                 const std::vector<PlyVertexProperty>& properties);

/** \brief Welds vertices whose positions are equal (or closer than tolerance); drops faces that
  * become degenerate by welding (two equal indices) and unreferenced vertices.
  * \param[in,out] mesh the mesh
  * \param[in] tolerance distance under which two vertices are one (0 = bitwise equal)
  * \return the number of vertices removed
  */
Eigen::Index
weldVertices (TriangleMesh& mesh, double tolerance = 0.0);

} // namespace autopose
