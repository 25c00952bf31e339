// autopose_benchmark_motion_readings: reads what `autopose_benchmark_motion -dump dir` wrote (each
// posed case's scan, truth and every posed reading's MVC image, readings.csv) and measures, per
// reading, the verification evidence against its error: does the evidence separate right poses from
// wrong ones? Prints a table per reading and a summary of right against wrong kept readings.
#include <autopose/common/tool_main.h>
#include <autopose/common/command_line.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/mesh_io.h>
#include <autopose/common/default_template.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/pose_verification.h>
#include <autopose/simulation/poseable_template.h>
#include <autopose/simulation/skeleton.h>

#include <pcl/console/parse.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <Eigen/Eigenvalues>
#include <pcl/console/print.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;

namespace {

/** One row of readings.csv. */
struct Reading
{
  std::string name, kind, why;
  int index = 0, swap_mask = 0;
  bool chosen = false, uncertain = false;
  double elastic = 0.0, vertex_mm = NAN, confidence = NAN;
};

std::vector<Reading>
readCsv (const std::string& path)
{
  std::ifstream in (path);
  if (!in)
    throw std::runtime_error ("Cannot read '" + path + "' (give the folder of autopose_benchmark_motion -dump).");
  std::vector<Reading> rows;
  std::string line;
  while (std::getline (in, line)) {
    std::vector<std::string> f;
    std::stringstream ss (line);
    std::string cell;
    while (std::getline (ss, cell, ','))
      f.push_back (cell);
    if (f.size () < 17)
      continue;
    Reading r;
    r.name = f[0];
    r.index = std::stoi (f[1]);
    r.kind = f[2];
    r.swap_mask = std::stoi (f[3]);
    r.chosen = f[4] == "1";
    r.elastic = std::stod (f[7]);
    r.vertex_mm = std::stod (f[13]);
    r.why = f[14];
    r.confidence = std::stod (f[15]);
    r.uncertain = f[16] == "1";
    rows.push_back (r);
  }
  return rows;
}

std::string
fileName (std::string name)
{
  for (char& ch : name)
    if (!std::isalnum (static_cast<unsigned char> (ch)) && ch != '_' && ch != '-')
      ch = '_';
  return name;
}

/** Candidate evidence of one reading. */
struct Evidence
{
  autopose::registration::PoseVerification v;
  double far_scan = 0.0;          ///< share of scan points > 4 support distances from the posed surface
  double uncovered2 = 0.0;        ///< share of scan points > 2 support distances from the posed surface
  double sigma = 0.0;             ///< the scan's noise estimate (median plane-fit residual of 12 neighbours)
  double uncovered_noise = 0.0;   ///< share of scan points > max (support distance, 4 sigma) from the posed surface
  double unexplained_region = 0.0;///< share of scan points uncovered with at least half their 12 nearest scan points uncovered too
  double worst_region_far = 0.0;  ///< largest share, over the five extremity regions, of vertices > 4 support distances from the scan
  double worst_region_near_miss = 0.0; ///< largest share of an extremity region hovering 1-4 support distances
  std::string worst_part;         ///< the skeleton part with the largest mean vertex error against the truth
  double worst_part_mm = 0.0;
};

/** Where a reading's error sits: the part (dominant joint) with the largest mean vertex error. */
void
worstPart (const autopose::TriangleMesh& posed, const autopose::TriangleMesh& truth, const std::vector<int>& dom, Evidence& e)
{
  std::map<int, std::pair<double, int>> sum;
  for (Eigen::Index i = 0; i < posed.numVertices (); ++i) {
    auto& s = sum[dom[static_cast<std::size_t> (i)]];
    s.first += (posed.vertices.row (i) - truth.vertices.row (i)).norm ();
    ++s.second;
  }
  for (const auto& [joint, s] : sum)
    if (s.second > 0 && 1000.0 * s.first / s.second > e.worst_part_mm) {
      e.worst_part_mm = 1000.0 * s.first / s.second;
      e.worst_part = autopose::jointName (joint);
    }
}

/** Median over the scan points of the rms distance of their 12 nearest neighbours to the plane
  * fitted through them: the noise along the normal (a clean scan: its curvature, ~1 mm). */
double
noiseSigma (const Eigen::MatrixX3d& scan)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
  for (Eigen::Index i = 0; i < scan.rows (); ++i)
    cloud->push_back (pcl::PointXYZ (static_cast<float> (scan (i, 0)), static_cast<float> (scan (i, 1)), static_cast<float> (scan (i, 2))));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud (cloud);
  std::vector<int> index;
  std::vector<float> d2;
  std::vector<double> residual;
  for (Eigen::Index i = 0; i < scan.rows (); i += 4) {
    tree.nearestKSearch (cloud->points[static_cast<std::size_t> (i)], 12, index, d2);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero ();
    for (int j : index)
      mean += scan.row (j).transpose ();
    mean /= static_cast<double> (index.size ());
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero ();
    for (int j : index)
      c += (scan.row (j).transpose () - mean) * (scan.row (j).transpose () - mean).transpose ();
    residual.push_back (std::sqrt (std::max (0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> (c / static_cast<double> (index.size ())).eigenvalues ()[0])));
  }
  std::nth_element (residual.begin (), residual.begin () + static_cast<long> (residual.size () / 2), residual.end ());
  return residual[residual.size () / 2];
}

Evidence
measure (const autopose::TriangleMesh& posed, const Eigen::MatrixX3d& scan, double elastic, const autopose::TriangleMesh& rest,
         const std::array<int, 5>& tips)
{
  Evidence e;
  e.v = autopose::registration::verifyPose (posed, scan, elastic);
  const double r = e.v.support_distance;
  const Eigen::VectorXd to_mesh = autopose::registration::pointToMeshDistances (posed, scan);
  e.far_scan = static_cast<double> ((to_mesh.array () > 4.0 * r).count ()) / static_cast<double> (scan.rows ());
  e.uncovered2 = static_cast<double> ((to_mesh.array () > 2.0 * r).count ()) / static_cast<double> (scan.rows ());
  e.sigma = noiseSigma (scan);
  {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud (new pcl::PointCloud<pcl::PointXYZ>);
    for (Eigen::Index i = 0; i < scan.rows (); ++i)
      cloud->push_back (pcl::PointXYZ (static_cast<float> (scan (i, 0)), static_cast<float> (scan (i, 1)), static_cast<float> (scan (i, 2))));
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setInputCloud (cloud);
    std::vector<int> index;
    std::vector<float> d2;
    int region = 0;
    for (Eigen::Index i = 0; i < scan.rows (); ++i) {
      if (!(to_mesh[i] > r))
        continue;
      tree.nearestKSearch (cloud->points[static_cast<std::size_t> (i)], 13, index, d2);
      int off = 0;
      for (int j : index)
        off += j != i && to_mesh[j] > r;
      region += off >= 6;
    }
    e.unexplained_region = static_cast<double> (region) / static_cast<double> (scan.rows ());
  }
  e.uncovered_noise = static_cast<double> ((to_mesh.array () > std::max (r, 4.0 * e.sigma)).count ()) / static_cast<double> (scan.rows ());
  const double height = (rest.vertices.colwise ().maxCoeff () - rest.vertices.colwise ().minCoeff ()).maxCoeff ();
  for (int tip : tips) {
    int n = 0, far = 0, near_miss = 0;
    for (Eigen::Index i = 0; i < rest.numVertices (); ++i)
      if ((rest.vertices.row (i) - rest.vertices.row (tip)).norm () <= 0.12 * height) {
        ++n;
        const double d = e.v.vertex_scan_distance[i];
        far += d > 4.0 * r;
        near_miss += d > r && d <= 4.0 * r;
      }
    if (n > 0) {
      e.worst_region_far = std::max (e.worst_region_far, static_cast<double> (far) / n);
      e.worst_region_near_miss = std::max (e.worst_region_near_miss, static_cast<double> (near_miss) / n);
    }
  }
  return e;
}

std::string
setOf (const std::string& name)
{
  if (name.rfind ("Boxing_Toes", 0) == 0)
    return "held out";
  if (name.rfind ("01_0", 0) == 0)
    return "CMU";
  return "presets";
}

} // namespace

static int
runTool (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h") || find_switch (argc, argv, "--help") || argc < 2) {
    print_info ("Syntax is: %s -dump dir\n  Per reading of every case autopose_benchmark_motion -dump wrote: the verification\n"
                "  evidence against the reading's error; then right against wrong kept readings.\n", argv[0]);
    return 0;
  }
  static const autopose::CommandLineOptions command_line{{"-dump"}, {}};
  if (const std::string bad = autopose::checkCommandLine (argc, argv, command_line); !bad.empty ()) {
    print_error ("%s\n", bad.c_str ());
    return 1;
  }
  std::string dir;
  parse_argument (argc, argv, "-dump", dir);
  const std::vector<Reading> rows = readCsv (dir + "/readings.csv");
  const autopose::PoseableTemplate poseable = autopose::PoseableTemplate::fromDefaultTemplate ();
  const std::array<int, 5> tips = poseable.extremities ().asArray ();
  {
    const autopose::TriangleMesh& rest = poseable.restMesh ();
    const double height = (rest.vertices.colwise ().maxCoeff () - rest.vertices.colwise ().minCoeff ()).maxCoeff ();
    for (double f : {0.06, 0.12}) {
      double part = 0.0, total = 0.0;
      for (Eigen::Index t = 0; t < rest.numFaces (); ++t) {
        const Eigen::Vector3d a = rest.vertices.row (rest.faces (t, 0)).transpose ();
        const double area = 0.5 * ((rest.vertices.row (rest.faces (t, 1)).transpose () - a).cross (rest.vertices.row (rest.faces (t, 2)).transpose () - a)).norm ();
        total += area;
        if ((a - rest.vertices.row (tips[1]).transpose ()).norm () <= f * height)
          part += area;
      }
      std::printf ("left hand region within %.2f H: %.4f of the surface\n", f, part / total);
    }
  }
  std::map<std::string, Eigen::MatrixX3d> scans;
  std::map<std::string, autopose::TriangleMesh> truths;
  const std::vector<int> dom = poseable.dominantJoint ();
  std::printf ("| set | case | reading | kept | judged | vertex mm | conf | score | s2m mm | uncovered | near miss | far scan | region far | region near miss | normals | worst part | uncovered 2r | sigma mm | uncovered noise | unexplained region |\n");
  std::printf ("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Reading& row : rows) {
    const std::string base = dir + "/" + fileName (row.name);
    if (!scans.count (row.name))
      scans[row.name] = autopose::cloudToPoints (*autopose::loadCloud (base + "_scan.pcd"));
    const autopose::TriangleMesh posed = autopose::loadMesh (base + "_reading" + std::to_string (row.index) + ".ply");
    Evidence e = measure (posed, scans[row.name], row.elastic, poseable.restMesh (), tips);
    if (!truths.count (row.name))
      truths[row.name] = autopose::loadMesh (base + "_truth.ply");
    worstPart (posed, truths[row.name], dom, e);
    std::printf ("| %s | %s | %d %s | %s | %s | %.1f | %.2f | %.3g | %.2f | %.4f | %.4f | %.4f | %.3f | %.3f | %.3f | %s %.0f mm | %.4f | %.1f | %.4f | %.4f |\n",
                 setOf (row.name).c_str (), row.name.c_str (), row.swap_mask, row.kind.c_str (), row.chosen ? (row.uncertain ? "kept, uncertain" : "kept") : "",
                 row.why.c_str (), row.vertex_mm, row.confidence, e.v.score, 1000.0 * e.v.scan_to_mesh, 1.0 - e.v.scan_covered,
                 e.v.near_miss_fraction, e.far_scan, e.worst_region_far, e.worst_region_near_miss, e.v.normal_agreement,
                 e.worst_part.c_str (), e.worst_part_mm, e.uncovered2, 1000.0 * e.sigma, e.uncovered_noise, e.unexplained_region);
    std::fflush (stdout);
  }
  return 0;
}

int
main (int argc, char** argv)
{
  return autopose::runToolMain (argc, argv, runTool);
}
