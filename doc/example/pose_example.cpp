// How autopose slots into a PCL pipeline: clean the scan with standard PCL filters, then pose the
// template with the library's pipeline (poseTemplate: extremity correspondences, hypotheses,
// gradient flow, acceptance rules), the same call autopose_pose and the benchmark make. Built and
// run by ctest (test_pose_example).
//
//   pose_example template.obj scan.pcd posed.ply
#include <autopose/common/cloud_io.h>
#include <autopose/common/mesh_io.h>
#include <autopose/registration/posing_pipeline.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>

#include <iostream>

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

int
main (int argc, char** argv)
{
  if (argc < 4)
  {
    std::cerr << "usage: " << argv[0] << " template.obj scan posed.ply\n";
    return 1;
  }
  try
  {
    // 1. Template (rest pose) and its bundle: control volume + mean value weights, cached.
    const autopose::TriangleMesh mesh = autopose::loadMesh (argv[1]);
    const autopose::TemplateBundle bundle = autopose::loadOrBuildTemplateBundle (
        mesh, autopose::defaultTemplateBundleCachePath (mesh, autopose::TemplateBundleOptions ()));

    // 2. The scan, cleaned with standard PCL filters.
    Cloud::Ptr raw = autopose::loadCloud (argv[2]), voxel (new Cloud), scan (new Cloud);
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud (raw);
    grid.setLeafSize (0.01f, 0.01f, 0.01f);  // 1 cm (metres)
    grid.filter (*voxel);
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud (voxel);
    sor.setMeanK (16);
    sor.setStddevMulThresh (3.0);
    sor.filter (*scan);

    // 3. The posing, with the squeezed GPS embeddings (paper §2.1) as extra extremity candidates.
    autopose::registration::PoseOptions options;
    options.use_embeddings = true;
    options.scan_name = argv[2];
    const autopose::registration::PoseResult result = autopose::registration::poseTemplate (bundle, *scan, options);
    std::cout << autopose::registration::poseReport (result, [] (double m) { return std::to_string (1000.0 * m) + " mm"; });
    if (result.status != autopose::registration::PoseStatus::posed)
    {
      std::cerr << result.reason << "\n";
      return 1;
    }
    autopose::saveMeshPLY (argv[3], result.posed);
    std::cout << "scan " << raw->size () << " -> " << scan->size () << " points, " << result.correspondences.size ()
              << " correspondences, median scan -> mesh " << 1000.0 * result.median_scan_to_mesh << " mm, inverted tets "
              << result.flow.inverted_tetrahedra << (result.converged ? ", converged" : ", NOT converged") << "\n";
    return result.converged ? 0 : 1;
  }
  catch (const std::exception& e)
  {
    std::cerr << e.what () << "\n";
    return 1;
  }
}
