// How autopose slots into a PCL pipeline: clean the scan with standard PCL filters, embed both
// bodies (GPSEstimation), find extremity correspondences, reject the inconsistent ones, and pose
// the template by gradient flow. Built and run by ctest (test_pose_example).
//
//   pose_example template.obj scan.pcd posed.ply
#include <autopose/common/cloud_io.h>
#include <autopose/common/mesh_io.h>
#include <autopose/features/gps_estimation.h>
#include <autopose/registration/correspondence_rejection_extrema.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>

#include <iostream>

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// The first three GPS coordinates of every point as a matrix (the estimator's embedding input).
static Eigen::MatrixXd
embed (const Cloud::Ptr& cloud)
{
  autopose::GPSEstimation<pcl::PointXYZ, autopose::GPSSignature3> gps;
  gps.setInputCloud (cloud);
  pcl::PointCloud<autopose::GPSSignature3> out;
  gps.compute (out);
  Eigen::MatrixXd m (cloud->size (), 3);
  for (std::size_t i = 0; i < out.size (); ++i)
    for (int k = 0; k < 3; ++k)
      m (i, k) = out[i].gps[k];
  return m;
}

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
    auto bundle = std::make_shared<const autopose::TemplateBundle> (autopose::loadOrBuildTemplateBundle (
        mesh, autopose::defaultTemplateBundleCachePath (mesh, autopose::TemplateBundleOptions ())));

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

    // 3. Template samples (where the correspondences live) and both GPS embeddings.
    const autopose::MeshSamples samples = autopose::sampleMeshUniform (mesh, 8000, 42);
    Cloud::Ptr source (new Cloud);
    for (Eigen::Index i = 0; i < samples.points.rows (); ++i)
      source->push_back (pcl::PointXYZ (samples.points (i, 0), samples.points (i, 1), samples.points (i, 2)));

    // 4. Extremity correspondences + rejection.
    auto estimation = pcl::make_shared<autopose::registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>> ();
    estimation->setSourceLocations (samples.locations);
    estimation->setSourceEmbedding (embed (source));
    estimation->setTargetEmbedding (embed (scan));
    auto rejector = pcl::make_shared<autopose::registration::CorrespondenceRejectorExtremaResidual> ();

    // 5. Gradient-flow posing; the estimator and rejector run inside align ().
    autopose::registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
    reg.setTemplateBundle (bundle);
    reg.setInputSource (source);
    reg.setInputTarget (scan);
    reg.setCorrespondenceEstimation (estimation);
    reg.addCorrespondenceRejector (rejector);
    pcl::PolygonMesh posed;
    reg.align (posed);
    if (posed.polygons.empty ())
    {
      std::cerr << "posing failed: " << reg.getErrorMessage () << "\n";
      return 1;
    }
    autopose::saveMeshPLY (argv[3], reg.getPosedTemplate ());
    std::cout << "scan " << raw->size () << " -> " << scan->size () << " points, " << reg.getCorrespondences ().size ()
              << " correspondences, fitness " << reg.getFitnessScore () << ", inverted tets "
              << reg.getNumberOfInvertedTetrahedra () << (reg.hasConverged () ? ", converged" : ", NOT converged") << "\n";
    return reg.hasConverged () ? 0 : 1;
  }
  catch (const std::exception& e)
  {
    std::cerr << e.what () << "\n";
    return 1;
  }
}
