#include <autopose/common/cloud_io.h>
#include <autopose/common/coordinate_checks.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>

#include "file_checks.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/obj_io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>

namespace autopose {

namespace {

std::string
supportedCloudFormats ()
{
  return ".pcd, .ply, .obj, .xyz (or .txt, .asc), or a mesh format (.off, .stl, .vtk, .dae, .zae, .gltf, .glb)";
}

bool
hasXYZ (const pcl::PCLPointCloud2& blob)
{
  int found = 0;
  for (const auto& f : blob.fields)
    if (f.name == "x" || f.name == "y" || f.name == "z")
      ++found;
  return found == 3;
}

/** Bytes the blob's header promises; a reader that lost data gives less. */
void
requireComplete (const pcl::PCLPointCloud2& blob, const std::string& path)
{
  const std::size_t expected = static_cast<std::size_t> (blob.width) * blob.height * blob.point_step;
  if (blob.data.size () < expected)
    throw FileError ("'" + path + "': truncated (" + std::to_string (blob.data.size ()) + " bytes of point data, " +
                     std::to_string (expected) + " expected)");
}

/** The points without NaN (a sensor's "no return"); an infinite coordinate is no sensor's
  * convention and is refused, naming the point. */
pcl::PointCloud<pcl::PointXYZ>::Ptr
finitePoints (const pcl::PointCloud<pcl::PointXYZ>& in, const std::string& path)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr out (new pcl::PointCloud<pcl::PointXYZ>);
  out->reserve (in.size ());
  for (std::size_t i = 0; i < in.size (); ++i) {
    const auto& p = in[i];
    if (std::isinf (p.x) || std::isinf (p.y) || std::isinf (p.z))
      throw FileError ("'" + path + "': point " + std::to_string (i) + " has an infinite coordinate (" +
                       std::to_string (p.x) + ", " + std::to_string (p.y) + ", " + std::to_string (p.z) +
                       "); only NaN marks a missing point");
    if (std::isfinite (p.x) && std::isfinite (p.y) && std::isfinite (p.z))
      out->push_back (p);
  }
  out->width = static_cast<std::uint32_t> (out->size ());
  out->height = 1;
  out->is_dense = true;
  out->sensor_origin_ = in.sensor_origin_;
  out->sensor_orientation_ = in.sensor_orientation_;
  return out;
}

/** XYZ text has no header and no standard: "x y z [more columns]" per line, separated by blanks or
  * commas, '#' comments and blank lines skipped. PCL's ASCIIReader silently skips every line whose
  * column count differs from its field list, so lines are read here and a bad one is an error
  * that names its line number. */
void
readXYZText (const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  std::ifstream in (path);
  std::string line;
  std::size_t number = 0;
  while (std::getline (in, line)) {
    ++number;
    const std::size_t hash = line.find ('#');
    if (hash != std::string::npos)
      line.erase (hash);
    std::replace (line.begin (), line.end (), ',', ' ');
    if (line.find_first_not_of (" \t\r") == std::string::npos)
      continue;
    const char* cursor = line.c_str ();
    float xyz[3];
    for (float& value : xyz) {
      char* end = nullptr;
      value = std::strtof (cursor, &end);
      if (end == cursor)
        throw FileError ("'" + path + "': line " + std::to_string (number) +
                         " does not start with three numbers x y z: '" + line + "'");
      cursor = end;
    }
    cloud.push_back (pcl::PointXYZ (xyz[0], xyz[1], xyz[2]));
  }
  if (in.bad ())
    throw FileError ("'" + path + "': read error at line " + std::to_string (number));
}

bool
endsWithLineEnd (const std::string& path)
{
  std::ifstream in (path, std::ios::binary | std::ios::ate);
  if (!in || in.tellg () <= 0)
    return false;
  in.seekg (-1, std::ios::end);
  return in.get () == '\n';
}

bool
xyzAreFloats (const pcl::PCLPointCloud2& blob)
{
  for (const auto& f : blob.fields)
    if ((f.name == "x" || f.name == "y" || f.name == "z") && (f.datatype != pcl::PCLPointField::FLOAT32 || f.count != 1))
      return false;
  return true;
}

/** One value of a field of any numeric type, as a double. */
double
fieldValue (const std::uint8_t* at, std::uint8_t datatype)
{
  switch (datatype) {
  case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy (&v, at, 1); return v; }
  case pcl::PCLPointField::UINT8: { std::uint8_t v; std::memcpy (&v, at, 1); return v; }
  case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy (&v, at, 2); return v; }
  case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy (&v, at, 2); return v; }
  case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy (&v, at, 4); return v; }
  case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy (&v, at, 4); return v; }
  case pcl::PCLPointField::FLOAT32: { float v; std::memcpy (&v, at, 4); return v; }
  case pcl::PCLPointField::FLOAT64: { double v; std::memcpy (&v, at, 8); return v; }
  default: return std::numeric_limits<double>::quiet_NaN ();
  }
}

std::size_t
fieldBytes (std::uint8_t datatype)
{
  switch (datatype) {
  case pcl::PCLPointField::INT8: case pcl::PCLPointField::UINT8: return 1;
  case pcl::PCLPointField::INT16: case pcl::PCLPointField::UINT16: return 2;
  case pcl::PCLPointField::INT32: case pcl::PCLPointField::UINT32: case pcl::PCLPointField::FLOAT32: return 4;
  case pcl::PCLPointField::FLOAT64: return 8;
  default: return 0;
  }
}

/** x, y, z of any numeric type (double, uint16...): pcl::fromPCLPointCloud2 matches PointXYZ's
  * float fields by type and leaves other types at zero without a word. A double beyond float's
  * range becomes infinite and is refused by finitePoints. */
void
xyzFromAnyNumericType (const pcl::PCLPointCloud2& blob, const std::string& path, pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  const pcl::PCLPointField* xyz[3] = {nullptr, nullptr, nullptr};
  for (const auto& f : blob.fields)
    for (int k = 0; k < 3; ++k)
      if (f.name == std::string (1, static_cast<char> ('x' + k)))
        xyz[k] = &f;
  for (const pcl::PCLPointField* f : xyz) {
    const std::size_t bytes = fieldBytes (f->datatype);
    if (bytes == 0 || f->count != 1 || f->offset + bytes > blob.point_step)
      throw FileError ("'" + path + "': field '" + f->name + "' has type code " + std::to_string (f->datatype) + " and count " +
                       std::to_string (f->count) + "; x, y and z must be single numbers (int, uint or float of any size)");
  }
  const std::size_t n = static_cast<std::size_t> (blob.width) * blob.height;
  cloud.resize (n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* point = blob.data.data () + i * blob.point_step;
    for (int k = 0; k < 3; ++k)
    {
      const double v = fieldValue (point + xyz[k]->offset, xyz[k]->datatype);
      cloud[i].data[k] = std::abs (v) <= std::numeric_limits<float>::max () || std::isnan (v)
                             ? static_cast<float> (v) : std::copysign (std::numeric_limits<float>::infinity (), v);
    }
  }
  cloud.width = static_cast<std::uint32_t> (n);
  cloud.height = 1;
}

void
readBlob (const std::string& path, const std::string& ext, pcl::PCLPointCloud2& blob)
{
  int rc = -1;
  if (ext == "pcd") {
    detail::requireSanePCDHeader (path);  // PCL's reader trusts every count it reads
    pcl::PCDReader reader;
    pcl::PCLPointCloud2 header;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned data_idx = 0;
    if (reader.readHeader (path, header, origin, orientation, version, data_type, data_idx) < 0)
      throw FileError ("'" + path + "': not a PCD file (its header cannot be read)");
    // PCL 1.13's reader crashes on a header without fields (e.g. a text file named .pcd).
    if (header.fields.empty () || header.point_step == 0)
      throw FileError ("'" + path + "': not a PCD file (no FIELDS/SIZE in its header)");
    if (static_cast<std::uintmax_t> (header.width) * header.height == 0)
      throw FileError ("'" + path + "': holds no points (its header announces 0)");
    // data_type 1 = binary: the size is known from the header (compressed data is checked by PCL).
    const std::uintmax_t expected =
        data_idx + static_cast<std::uintmax_t> (header.point_step) * header.width * header.height;
    if (data_type == 1 && detail::fileSize (path) < expected)
      throw FileError ("'" + path + "': truncated binary PCD (" + std::to_string (detail::fileSize (path)) +
                       " bytes, its header announces " + std::to_string (expected) + ")");
    rc = reader.read (path, blob);
  }
  else if (ext == "ply") {
    detail::requireCompletePLY (path);
    const pcl::console::VERBOSITY_LEVEL level = pcl::console::getVerbosityLevel ();
    pcl::console::setVerbosityLevel (pcl::console::L_ERROR);  // faces, camera: unused here
    pcl::PLYReader reader;
    rc = reader.read (path, blob);
    pcl::console::setVerbosityLevel (level);
  }
  else if (ext == "obj") {
    // PCL's OBJ reader wants space-separated "v x y z" lines; Assimp reads the rest
    // (tab-separated files, e.g. bodies_apose), welded by exact position.
    detail::requireWholeOBJVertexLines (path);
    pcl::OBJReader reader;
    const pcl::console::VERBOSITY_LEVEL level = pcl::console::getVerbosityLevel ();
    pcl::console::setVerbosityLevel (pcl::console::L_ALWAYS);  // its failure is handled below
    rc = reader.read (path, blob);
    pcl::console::setVerbosityLevel (level);
    if (rc < 0) {
      const std::vector<Eigen::Vector3d> points = detail::loadVerticesWithAssimp (path);
      if (points.empty ())
        throw FileError ("'" + path + "': holds no points (no vertex)");
      pcl::PointCloud<pcl::PointXYZ> cloud;
      cloud.resize (points.size ());
      for (std::size_t i = 0; i < points.size (); ++i)
        cloud[i].getVector3fMap () = points[i].cast<float> ();
      pcl::toPCLPointCloud2 (cloud, blob);
      rc = 0;
    }
  }
  else {  // xyz text
    pcl::PointCloud<pcl::PointXYZ> cloud;
    readXYZText (path, cloud);
    if (cloud.empty ())
      throw FileError ("'" + path + "': holds no points (only comments or blank lines)");
    pcl::toPCLPointCloud2 (cloud, blob);
    rc = 0;
  }
  if (rc < 0)
    throw FileError ("'" + path + "': cannot be read as a ." + ext + " point cloud (the reader failed; is the file complete?)");
}

} // namespace

pcl::PointCloud<pcl::PointXYZ>::Ptr
loadCloud (const std::string& path)
{
  const std::string ext = detail::fileExtension (path);
  const bool blob_format = ext == "pcd" || ext == "ply" || ext == "obj" || ext == "xyz" || ext == "txt" || ext == "asc";
  const bool mesh_format = ext == "off" || ext == "stl" || ext == "vtk" || ext == "dae" || ext == "zae" ||
                           ext == "gltf" || ext == "glb";
  if (!blob_format && !mesh_format)
    throw FileError ("'" + path + "': unknown point cloud extension '" + (ext.empty () ? "" : "." + ext) +
                     "' (expected " + supportedCloudFormats () + ")");
  detail::requireReadableFile (path);

  pcl::PointCloud<pcl::PointXYZ> raw;
  if (mesh_format) {
    if (ext == "off")
      detail::requireCompleteOFF (path);
    // All vertices, faces or not (a point-only file is a cloud too).
    const std::vector<Eigen::Vector3d> points =
        ext == "vtk" ? detail::loadVerticesWithVTK (path) : detail::loadVerticesWithAssimp (path);
    raw.resize (points.size ());
    for (std::size_t i = 0; i < points.size (); ++i)
      raw[i].getVector3fMap () = points[i].cast<float> ();
  }
  else {
    pcl::PCLPointCloud2 blob;
    readBlob (path, ext, blob);
    if (!hasXYZ (blob))
      throw FileError ("'" + path + "': has no x, y, z fields (a point cloud needs them)");
    requireComplete (blob, path);
    if (static_cast<std::uintmax_t> (blob.width) * blob.height == 0)  // PCL's conversion indexes data[0]
      throw FileError ("'" + path + "': holds no points");
    if (xyzAreFloats (blob))
      pcl::fromPCLPointCloud2 (blob, raw);
    else
      xyzFromAnyNumericType (blob, path, raw);
  }
  if (raw.empty ())
    throw FileError ("'" + path + "': holds no points");
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = finitePoints (raw, path);
  if (cloud->empty ())
    throw FileError ("'" + path + "': all " + std::to_string (raw.size ()) +
                     " points have a NaN coordinate (no usable point)");
  requirePlausibleCoordinates (*cloud, path);
  if ((ext == "obj" || ext == "xyz" || ext == "txt" || ext == "asc") && !endsWithLineEnd (path))
    PCL_WARN ("[autopose] '%s': its last line has no line end, so the file may be cut; read %zu points.\n", path.c_str (),
              cloud->size ());
  return cloud;
}

void
saveCloudPCD (const std::string& path, const pcl::PointCloud<pcl::PointXYZ>& cloud)
{
  detail::writeAtomically (path, [&] (const std::string& temp) {
    return pcl::io::savePCDFileBinary (temp, cloud) == 0;
  });
}

} // namespace autopose
