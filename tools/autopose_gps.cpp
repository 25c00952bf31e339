// autopose_gps: the (squeezed) GPS embedding of a body (paper §2.1) as a PCD of signatures;
// -vis / -screenshot show the body coloured by phi_1 beside the embedding (paper Figure 3).

#include <autopose/common/cloud_downsampling.h>
#include <autopose/common/command_line.h>
#include <autopose/common/tool_main.h>
#include <autopose/common/text_io.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/exceptions.h>
#include <autopose/common/mesh_io.h>
#include <autopose/features/gps_estimation.h>
#include <autopose/surface/mesh_sampling.h>

#include <pcl/common/common.h>
#include <pcl/console/time.h>
#include <pcl/console/parse.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/visualization/pcl_visualizer.h>

#include "display_check.h"
#include "visualizer_teardown.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

using namespace pcl::console;

namespace {

void
printHelp (const char* name)
{
  print_error ("Syntax is: %s in.{pcd,ply,obj,off,stl,xyz,...} out.pcd <options>\n", name);
  print_info ("  Computes the GPS embedding (phi_i / sqrt(lambda_i), unit-area normalised, doc/gps.md).\n");
  print_info ("  A mesh is resampled area-uniformly; a cloud (or a mesh with -samples 0) is used as is.\n");
  print_info ("  where options are:\n");
  print_info ("     -n k            = eigenpairs, 1..16 (default: ");
  print_value ("3");
  print_info ("; <= 3 writes GPSSignature3, else GPSSignature16)\n");
  print_info ("     -samples N      = area-uniform samples of a mesh, 0..200000, 0 = its vertices (default: ");
  print_value ("25000");
  print_info (")\n");
  print_info ("     -k K            = neighbour rank that sets the graph radius r, 1..200 (default: ");
  print_value ("20");
  print_info (")\n");
  print_info ("     -radius_scale s = multiplies r, 0.1..5 (default: ");
  print_value ("1");
  print_info (")\n");
  print_info ("     -kernel_scale s = multiplies h = r^2/36, 0.01..100 (default: ");
  print_value ("1");
  print_info (")\n");
  print_info ("     -cutoff c       = drop edges lighter than c x peak weight, 0..0.5, 0 = paper's graph (default: ");
  print_value ("0.01");
  print_info (")\n");
  print_info ("     -refuse 0/1     = refuse a neighbour graph in pieces instead of embedding the largest (default: ");
  print_value ("0");
  print_info (")\n");
  print_info ("     -seed s         = seed of the sampler and the radius probes (default: ");
  print_value ("42");
  print_info (")\n");
  print_info ("     -max_points n   = a cloud of more than 1.5 n points is voxel-down-sampled to about n, 1000..200000 (default: ");
  print_value ("25000");
  print_info (")\n");
  print_info ("     -points f.pcd   = also write the embedded points (the samples of a mesh)\n");
  print_info ("     -vis            = show the body coloured by phi_1 beside the embedding\n");
  print_info ("     -screenshot f.png = render that view off-screen to f.png (needs a display, e.g. xvfb-run -a)\n");
  print_info ("     -h              = this help\n");
}

pcl::PointCloud<pcl::PointXYZ>::Ptr
loadBody (const std::string& path, int samples, std::uint64_t seed)
{
  std::string ext = path.substr (path.find_last_of ('.') + 1);
  std::transform (ext.begin (), ext.end (), ext.begin (), [] (unsigned char c) { return static_cast<char> (std::tolower (c)); });
  const bool cloud_only = ext == "pcd" || ext == "xyz" || ext == "txt" || ext == "asc";  // as loadCloud
  if (samples > 0 && !cloud_only) {
    autopose::TriangleMesh mesh;
    bool is_mesh = true;
    try {
      mesh = autopose::loadMesh (path);
    }
    catch (const autopose::FileError& e) {
      // A mesh file without faces is a cloud (e.g. an OBJ of vertices only).
      if (std::string (e.what ()).find ("holds no triangles") == std::string::npos)
        throw;
      is_mesh = false;
    }
    if (is_mesh) {
      print_info ("Sampling ");
      print_value ("%d", samples);
      print_info (" points on the mesh (%ld vertices, %ld triangles)\n", static_cast<long> (mesh.numVertices ()),
                  static_cast<long> (mesh.numFaces ()));
      const autopose::MeshSamples s = autopose::sampleMeshUniform (mesh, samples, seed);
      pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
      cloud->resize (s.points.rows ());
      for (Eigen::Index i = 0; i < s.points.rows (); ++i)
        (*cloud)[i].getVector3fMap () = s.points.row (i).transpose ().cast<float> ();
      return cloud;
    }
  }
  return autopose::loadCloud (path);
}

/** Colours by phi_1: the body (left) and its embedding scaled to the body's size (right). */
void
showEmbedding (const pcl::PointCloud<pcl::PointXYZ>& body, const autopose::SpectralEmbedding& e,
               const std::string& screenshot)
{
  pcl::PointCloud<pcl::PointXYZI>::Ptr left (new pcl::PointCloud<pcl::PointXYZI>);
  pcl::PointCloud<pcl::PointXYZI>::Ptr right (new pcl::PointCloud<pcl::PointXYZI>);
  const Eigen::Index k = e.gps.cols ();
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D (body, lo, hi);
  const float body_size = (hi - lo).head<3> ().norm ();
  Eigen::Array3d emb_lo = Eigen::Array3d::Constant (1e300), emb_hi = -emb_lo;
  for (const int i : e.used_indices)
    for (int c = 0; c < std::min<Eigen::Index> (k, 3); ++c) {
      emb_lo[c] = std::min (emb_lo[c], e.gps (i, c));
      emb_hi[c] = std::max (emb_hi[c], e.gps (i, c));
    }
  const double emb_size = std::max (1e-12, (emb_hi - emb_lo).matrix ().norm ());
  // Both centred on the origin, so that one camera frames both viewports.
  const Eigen::Vector3f body_centre = 0.5f * (lo + hi).head<3> ();
  const Eigen::Array3d emb_centre = 0.5 * (emb_lo + emb_hi);
  for (const int i : e.used_indices) {
    pcl::PointXYZI p;
    p.getVector3fMap () = body[i].getVector3fMap () - body_centre;
    p.intensity = static_cast<float> (e.gps (i, 0));
    left->push_back (p);
    for (int c = 0; c < 3; ++c)
      p.data[c] = c < k ? static_cast<float> ((e.gps (i, c) - emb_centre[c]) / emb_size * body_size) : 0.0f;
    right->push_back (p);
  }
  autopose::tools::quietVtkWarnings ();
  pcl::visualization::PCLVisualizer viewer ("autopose_gps: body coloured by phi_1 | GPS embedding");
  const autopose::tools::VisualizerTeardown teardown (viewer);
  viewer.setSize (1200, 600);
  int v1 = 0, v2 = 1;
  viewer.createViewPort (0.0, 0.0, 0.5, 1.0, v1);
  viewer.createViewPort (0.5, 0.0, 1.0, 1.0, v2);
  viewer.setBackgroundColor (1.0, 1.0, 1.0, v1);
  viewer.setBackgroundColor (0.95, 0.95, 0.95, v2);
  pcl::visualization::PointCloudColorHandlerGenericField<pcl::PointXYZI> cl (left, "intensity");
  pcl::visualization::PointCloudColorHandlerGenericField<pcl::PointXYZI> cr (right, "intensity");
  viewer.addPointCloud<pcl::PointXYZI> (left, cl, "body", v1);
  viewer.addPointCloud<pcl::PointXYZI> (right, cr, "embedding", v2);
  viewer.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_POINT_SIZE, 2, "body");
  viewer.setPointCloudRenderingProperties (pcl::visualization::PCL_VISUALIZER_POINT_SIZE, 2, "embedding");
  viewer.addText ("body, colour = phi_1", 10, 10, 14, 0, 0, 0, "t1", v1);
  viewer.addText ("GPS embedding (first 3 coordinates)", 10, 10, 14, 0, 0, 0, "t2", v2);
  viewer.resetCamera ();
  if (!screenshot.empty ()) {
    viewer.spinOnce (200);
    viewer.saveScreenshot (screenshot);
    print_info ("Wrote ");
    print_value ("%s\n", screenshot.c_str ());
    return;
  }
  while (!viewer.wasStopped ())
    viewer.spinOnce (100);
}

template <typename Signature>
bool
run (const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, const autopose::SpectralEmbeddingParameters& par,
     int k_search, const std::string& out_path, const std::string& points_path, autopose::SpectralEmbedding& embedding)
{
  autopose::GPSEstimation<pcl::PointXYZ, Signature> gps;
  gps.setInputCloud (cloud);
  gps.setParameters (par);
  gps.setKSearch (k_search);
  pcl::PointCloud<Signature> out;
  pcl::console::TicToc tt;
  tt.tic ();
  gps.compute (out);
  if (out.empty ())
    return false;  // GPSEstimation said why (PCL_ERROR)
  const double ms = tt.toc ();
  embedding = gps.getEmbedding ();
  print_info ("Embedded ");
  print_value ("%zu", embedding.used_indices.size ());
  print_info (" of %zu points in ", cloud->size ());
  print_value ("%g", ms);
  print_info (" ms (graph %.3f s, eigen-solve %.3f s); r = %g, h = %g, %d graph piece(s)\n",
              embedding.build_seconds, embedding.solve_seconds, embedding.radius, embedding.kernel_width,
              embedding.num_components);
  print_info ("Eigenvalues (unit-area body):");
  for (Eigen::Index i = 0; i < embedding.eigenvalues.size (); ++i)
    print_value (" %.4g", embedding.eigenvalues[i]);
  print_info ("\nRelative eigengaps:");
  const Eigen::VectorXd gaps = embedding.eigengaps ();
  for (Eigen::Index i = 0; i < gaps.size (); ++i)
    print_value (" %.3f", gaps[i]);
  print_info ("\n");
  for (const int i : embedding.near_degenerate)
    print_warn ("Eigenvalues %d and %d are nearly equal: their eigenvectors may swap or mix.\n", i + 1, i + 2);
  // The signatures and the embedded points as a set: both whole, or neither.
  std::vector<autopose::OutputWriter> outputs = {
      {out_path, [&] (const std::string& temp) { return pcl::io::savePCDFileBinary (temp, out) == 0; }}};
  if (!points_path.empty ())
    outputs.emplace_back (points_path, [&] (const std::string& temp) { return pcl::io::savePCDFileBinary (temp, *cloud) == 0; });
  autopose::writeFilesAtomically (outputs);  // FileError names the file
  print_info ("Wrote ");
  print_value ("%s", out_path.c_str ());
  print_info (" (%zu signatures of %d values)\n", out.size (), Signature::descriptorSize ());
  if (!points_path.empty ()) {
    print_info ("Wrote ");
    print_value ("%s\n", points_path.c_str ());
  }
  return true;
}

/** The tool; main wraps it in autopose::runToolMain (every exception becomes a sentence, exit 1). */
int
runTool (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help")) {
    printHelp (argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{{"-cutoff", "-k", "-kernel_scale", "-max_points", "-n", "-points", "-radius_scale", "-refuse", "-samples", "-screenshot", "-seed"}, {"-vis"}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    pcl::console::print_error ("%s\n", bad.c_str ());
    return 1;
  }
  const std::vector<std::string> files = autopose::positionalArguments (argc, argv, command_line);
  if (const std::string missing = autopose::missingArgumentsMessage (files, {"in (a body file)", "out.pcd"}); !missing.empty ()) {
    print_error ("%s\n", missing.c_str ());
    return 1;
  }
  if (files.size () > 2) {
    print_error ("Too many file arguments ('%s' after the output); see -h.\n", files[2].c_str ());
    return 1;
  }
  const std::string in_path = files[0];
  const std::string out_path = files[1];
  if (out_path.size () < 4 || out_path.substr (out_path.size () - 4) != ".pcd") {
    print_error ("The output '%s' must be a .pcd file.\n", out_path.c_str ());
    return 1;
  }
  // Ranges: -radius_scale 5 already gives ~25 x k neighbours per point (r grows the graph
  // quadratically on a surface); -samples and -max_points 200,000 keep the eigen-solve in memory.
  int n = 3, samples = 25000, k = 20, refuse = 0, seed = 42, max_points = 25000;
  autopose::SpectralEmbeddingParameters par;
  autopose::parseOption (argc, argv, "-n", n, 1, 16);
  autopose::parseOption (argc, argv, "-samples", samples, 0, 200000);
  autopose::parseOption (argc, argv, "-max_points", max_points, 1000, 200000);
  autopose::parseOption (argc, argv, "-k", k, 1, 200);
  autopose::parseOption (argc, argv, "-radius_scale", par.radius_scale, 0.1, 5.0);
  autopose::parseOption (argc, argv, "-kernel_scale", par.kernel_scale, 0.01, 100.0);
  autopose::parseOption (argc, argv, "-cutoff", par.edge_weight_cutoff, 0.0, 0.5);
  autopose::parseOption (argc, argv, "-refuse", refuse, 0, 1);
  autopose::parseOption (argc, argv, "-seed", seed, 0, 2147483647);
  std::string points_path, screenshot;
  parse_argument (argc, argv, "-points", points_path);
  parse_argument (argc, argv, "-screenshot", screenshot);
  const bool vis = find_switch (argc, argv, "-vis");
  if (const std::string why = autopose::checkInputFile (in_path, "The input body"); !why.empty ()) {
    print_error ("%s\n", why.c_str ());
    return 1;
  }
  // Before the eigen-solve, not after it; none may be the input.
  if (const std::string why = autopose::checkOutputPaths ({out_path, points_path, screenshot}, {in_path}); !why.empty ()) {
    print_error ("%s\n", why.c_str ());
    return 1;
  }
  if (!autopose::tools::displayAvailable (vis || !screenshot.empty ()))
    return 1;
  par.num_eigenpairs = n;
  par.neighbour_rank = k;
  par.seed = static_cast<std::uint64_t> (seed);
  par.component_policy = refuse ? autopose::ComponentPolicy::kRefuse : autopose::ComponentPolicy::kLargest;

  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = loadBody (in_path, samples, par.seed);
  print_info ("Loaded ");
  print_value ("%zu", cloud->size ());
  print_info (" points from %s\n", in_path.c_str ());
  if (cloud->size () > static_cast<std::size_t> (1.5 * max_points)) {
    // As autopose_pose: the embedding of a 2M-point cloud needs minutes and gigabytes, and its
    // eigenvectors are as well resolved by ~25,000 points.
    cloud = autopose::voxelDownSample (*cloud, static_cast<std::size_t> (max_points));
    print_info ("Voxel-down-sampled to ");
    print_value ("%zu", cloud->size ());
    print_info (" points (-max_points %d)\n", max_points);
  }
  autopose::SpectralEmbedding e;
  const bool ok = n <= 3 ? run<autopose::GPSSignature3> (cloud, par, k, out_path, points_path, e)
                         : run<autopose::GPSSignature16> (cloud, par, k, out_path, points_path, e);
  if (!ok)
    return 1;
  if (vis || !screenshot.empty ())
    showEmbedding (*cloud, e, screenshot);
  return 0;
}

} // namespace

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}
