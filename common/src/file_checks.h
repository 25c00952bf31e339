#pragma once
// Private helpers shared by mesh_io.cpp and cloud_io.cpp (not installed).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace autopose {
namespace detail {

/** Lower-case extension without the dot ("" when there is none). */
std::string
fileExtension (const std::string& path);

/** Throws FileError when path does not exist, is not a regular file, is unreadable or empty. */
void
requireReadableFile (const std::string& path);

/** Size of a file in bytes. */
std::uintmax_t
fileSize (const std::string& path);

/** For a PLY file: the least number of bytes its header promises (header + element data; binary:
  * each scalar's size, a list only its length field, as its size depends on the data; ASCII: two
  * bytes per value), or 0 when the file does not start with "ply". Readers do not all notice a
  * truncated PLY (some fill the missing part with zeros) and allocate whatever a count says, so
  * loaders compare this with the file size.
  * \throws FileError naming path when a count is negative, not a number or over 2^31 - 1, or the
  *         header has no end_header */
std::uintmax_t
minimumPLYSize (const std::string& path);

/** Throws FileError naming path when a PCD header is cut (no DATA line), malformed (FIELDS, SIZE,
  * TYPE and COUNT disagree; a count that is not a non-negative integer) or promises more points
  * than the file can hold (binary: point_step x points bytes; ASCII: at least two bytes per value;
  * compressed: its uncompressed size must match and be reachable from its compressed size), so that
  * PCL's reader never allocates for a count the file cannot back. */
void
requireSanePCDHeader (const std::string& path);

/** Throws FileError naming path and the line when a "v" or "vn" line of an OBJ file has fewer
  * than three values: PCL 1.13's OBJ reader then reads past its token list and corrupts the heap
  * (a file cut inside its last vertex line). */
void
requireWholeOBJVertexLines (const std::string& path);

/** Throws FileError naming path when a legacy VTK file's POINTS or POLYGONS count is not a count
  * or promises more values than the rest of the file can hold: VTK 9.1 returns zeros for the
  * missing points of a cut file. */
void
requireSaneVTKCounts (const std::string& path);

/** Throws FileError naming path when an OFF file's vertex or face count is not a count, or the
  * file has fewer data lines than the counts need (one per vertex and per face): Assimp keeps
  * the part of a cut OFF file it could read without a word. */
void
requireCompleteOFF (const std::string& path);

/** Throws FileError naming path when a PLY file is truncated or malformed (a size check against
  * its header, then a full parse by PCL's PLY reader). */
void
requireCompletePLY (const std::string& path);

/** Every vertex position of every mesh in the file (points and lines included, node transforms
  * applied), read with Assimp and welded by exact position; for clouds in formats PCL cannot read
  * (e.g. tab-separated OBJ, STL, OFF, Collada, glTF).
  * \throws FileError naming path when Assimp cannot read it */
std::vector<Eigen::Vector3d>
loadVerticesWithAssimp (const std::string& path);

/** Every point of a legacy VTK file (faces or not), read as loadMesh reads it.
  * \throws FileError naming path when VTK cannot read it */
std::vector<Eigen::Vector3d>
loadVerticesWithVTK (const std::string& path);

/** Writes through write_temp (given a temporary name beside path; returns false on failure),
  * then renames over path, so that path is written whole or not at all.
  * \throws FileError naming path on failure (the temporary file is removed) */
void
writeAtomically (const std::string& path, const std::function<bool (const std::string&)>& write_temp);

} // namespace detail
} // namespace autopose
