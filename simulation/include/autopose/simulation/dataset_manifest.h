#pragma once

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace autopose {

/** \brief One case of the benchmark set written by autopose_make_dataset. Paths are relative
  * to the manifest's folder. \ingroup simulation
  */
struct DatasetCase
{
  std::string name;          ///< unique case name, e.g. "walking_three_sigma5"
  std::string pose;          ///< preset name or "random<seed>"
  std::string shape;         ///< "template" or "another_person"
  std::string cameras;       ///< "front", "three" or "complete"
  std::string noise;         ///< "clean", "gaussian" or "depth_camera" (NoiseModel defaults)
  double sigma = 0.0;        ///< Gaussian sigma in metres (0 for clean and depth_camera)
  std::string cloud;         ///< scan cloud, binary PCD (scan frame)
  std::string posed_mesh;    ///< posed mesh, PLY (template connectivity, mesh frame)
  std::string ground_truth;  ///< per-point ground truth (saveScanGroundTruth format)
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity (); ///< mesh frame -> scan frame
  std::size_t points = 0;    ///< points in the cloud
};

/** \brief Writes a manifest (tab-separated, one header line, format in doc/simulation.md).
  * \throws FileError naming the file on failure */
void
saveDatasetManifest (const std::string& path, const std::vector<DatasetCase>& cases);

/** \brief Reads a manifest written by saveDatasetManifest.
  * \throws FileError naming the file and line when it is missing or malformed */
std::vector<DatasetCase>
loadDatasetManifest (const std::string& path);

} // namespace autopose
