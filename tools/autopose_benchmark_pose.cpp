// autopose_benchmark_pose: accuracy and speed of the whole posing pipeline on ../shared/data
// (cases with and without ground truth) and the paper's Figure 10 (fit against noise).
// Prints the tables and writes them to doc/benchmark_pose.md (+ doc/benchmark_pose_noise.png).
#include <autopose/common/triangle_mesh.h>
#include <autopose/common/cloud_io.h>
#include <autopose/common/default_template.h>
#include <autopose/common/mesh_io.h>
#include <autopose/registration/extrema_correspondence_estimation.h>
#include <autopose/registration/mesh_distance.h>
#include <autopose/registration/non_rigid_gradient_flow_registration.h>
#include <autopose/surface/mesh_sampling.h>
#include <autopose/surface/template_bundle.h>

#include <pcl/console/parse.h>
#include <pcl/console/print.h>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkFreeTypeTools.h>
#include <vtkStdString.h>
#include <vtkPNGWriter.h>
#include <vtkTextProperty.h>

#include <sys/resource.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace pcl::console;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Estimation = autopose::registration::ExtremaCorrespondenceEstimation<pcl::PointXYZ, pcl::PointXYZ>;
using Registration = autopose::registration::NonRigidGradientFlowRegistration<pcl::PointXYZ, pcl::PointXYZ>;

namespace {

struct Case
{
  std::string name, template_path, scan_path, truth_path;  // truth empty: no ground truth
  bool ground_truth_correspondences = false;               // vertex i <-> vertex i (posing alone)
  double noise_mm = 0.0;                                   // Gaussian noise added to the scan
};

struct Row
{
  std::string name;
  bool ok = false;
  std::string note;
  double v_mean = NAN, v_rms = NAN, v_p95 = NAN;
  double s_mean = NAN, s_p95 = NAN, s_within = NAN;
  int inverted = -1;
  int iterations = 0;
  double t_bundle = 0, t_corr = 0, t_flow = 0, cpu_flow = 0;
  double peak_mb = 0;
  bool failure = false;
};

double
peakMegabytes ()
{
  rusage u;
  getrusage (RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}



std::map<std::string, std::shared_ptr<const autopose::TemplateBundle>> bundles;

Row
run (const Case& c)
{
  Row row;
  row.name = c.name;
  using clock = std::chrono::steady_clock;
  auto ms = [] (clock::time_point a) { return std::chrono::duration<double, std::milli> (clock::now () - a).count (); };
  try
  {
    const autopose::TriangleMesh mesh =
        c.template_path == "default" ? autopose::loadDefaultTemplate () : autopose::loadMesh (c.template_path);
    Cloud::Ptr scan = autopose::loadCloud (c.scan_path);
    const Eigen::MatrixX3d clean_scan = autopose::cloudToPoints (*scan);  // before noise: ground-truth lookup
    if (c.noise_mm > 0.0)
    {
      std::mt19937 rng (11);
      std::normal_distribution<float> g (0.0f, static_cast<float> (c.noise_mm / 1000.0 / std::sqrt (3.0)));
      for (auto& p : *scan)
        p.getVector3fMap () += Eigen::Vector3f (g (rng), g (rng), g (rng));
    }
    auto t0 = clock::now ();
    auto& bundle = bundles[c.template_path];
    if (!bundle)
    {
      autopose::TemplateBundleOptions options;
      bundle = std::make_shared<const autopose::TemplateBundle> (autopose::loadOrBuildTemplateBundle (
          mesh, autopose::defaultTemplateBundleCachePath (mesh, options), options));
    }
    row.t_bundle = ms (t0);

    t0 = clock::now ();
    pcl::CorrespondencesPtr corr (new pcl::Correspondences);
    Cloud::Ptr source;
    if (c.ground_truth_correspondences)
    {
      source = autopose::pointsToCloud (mesh.vertices);
      std::mt19937 rng (3);
      std::uniform_int_distribution<int> u (0, static_cast<int> (mesh.numVertices ()) - 1);
      // The scan point at truth vertex i (partial scans keep whole_target's points, reordered).
      const autopose::TriangleMesh truth = autopose::loadMesh (c.truth_path);
      // (loadCloud's point order need not be loadMesh's vertex order: look the points up.)
      const Eigen::MatrixX3d& sp = clean_scan;
      for (int j = 0; j < 60; ++j)
      {
        const int i = u (rng);
        Eigen::Index best;
        const double d2 = (sp.rowwise () - truth.vertices.row (i)).rowwise ().squaredNorm ().minCoeff (&best);
        if (d2 < 1e-12)
          corr->emplace_back (i, static_cast<int> (best), 0.0f);
      }
    }
    else
    {
      const autopose::MeshSamples samples = autopose::sampleMeshUniform (mesh, 20000, 42);
      source = autopose::pointsToCloud (samples.points);
      Estimation est;
      est.setSourceLocations (samples.locations);
      est.setInputSource (source);
      est.setInputTarget (scan);
      est.determineCorrespondences (*corr);
      if (!est.getTargetExtremities ().complete || corr->size () < 5)
      {
        row.note = "refused: " + est.getMessage ();
        row.failure = true;
        row.t_corr = ms (t0);
        return row;
      }
    }
    row.t_corr = ms (t0);

    t0 = clock::now ();
    const std::clock_t cpu0 = std::clock ();
    Registration reg;
    reg.setTemplateBundle (bundle);
    reg.setInputSource (source);
    reg.setInputTarget (scan);
    reg.setCorrespondences (corr);
    pcl::PointCloud<pcl::PointXYZ> out;
    reg.align (out);
    row.t_flow = ms (t0);
    row.cpu_flow = 1000.0 * static_cast<double> (std::clock () - cpu0) / CLOCKS_PER_SEC;
    if (out.empty ())
    {
      row.note = "align failed: " + reg.getErrorMessage ();
      row.failure = true;
      return row;
    }
    row.ok = true;
    row.iterations = reg.getResult ().iterations[0] + reg.getResult ().iterations[1];
    row.inverted = reg.getNumberOfInvertedTetrahedra ();
    if (!reg.hasConverged ())
      row.note = "not converged";
    const autopose::TriangleMesh& posed = reg.getPosedTemplate ();
    const auto s = autopose::registration::summarizeDistances (
        autopose::registration::pointToMeshDistances (posed, autopose::cloudToPoints (*scan)), 0.010);
    row.s_mean = 1000 * s.mean;
    row.s_p95 = 1000 * s.p95;
    row.s_within = 100 * s.fraction_within;
    if (!c.truth_path.empty ())
    {
      const autopose::TriangleMesh truth = autopose::loadMesh (c.truth_path);
      if (truth.numVertices () == posed.numVertices ())
      {
        const auto v = autopose::registration::summarizeDistances ((posed.vertices - truth.vertices).rowwise ().norm (), 0.01);
        row.v_mean = 1000 * v.mean;
        row.v_rms = 1000 * v.rms;
        row.v_p95 = 1000 * v.p95;
      }
    }
    // Failure as defined in the issue: mean vertex error > 30 mm or mean scan->mesh > 10 mm.
    // (With scan noise, the scan->mesh mean includes the noise itself: judged on the vertex error.)
    row.failure = (row.v_mean > 30.0) || (c.noise_mm == 0.0 && row.s_mean > 10.0);
  }
  catch (const std::exception& e)
  {
    row.note = std::string ("error: ") + e.what ();
    row.failure = true;
  }
  row.peak_mb = peakMegabytes ();
  return row;
}

std::string
fmt (double v, int precision = 1)
{
  if (std::isnan (v))
    return "–";
  std::ostringstream s;
  s.setf (std::ios::fixed);
  s.precision (precision);
  s << v;
  return s.str ();
}

std::string
table (const std::vector<Row>& rows)
{
  std::ostringstream t;
  t << "| case | vertex mean / RMS / p95 (mm) | scan→mesh mean / p95 (mm) | within 10 mm | inverted tets | iterations | "
       "bundle / corr. / flow (ms) | flow CPU (ms) | peak MB | failure | note |\n";
  t << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    t << "| " << r.name << " | " << fmt (r.v_mean) << " / " << fmt (r.v_rms) << " / " << fmt (r.v_p95) << " | "
      << fmt (r.s_mean) << " / " << fmt (r.s_p95) << " | " << fmt (r.s_within) << " % | "
      << (r.inverted < 0 ? std::string ("–") : std::to_string (r.inverted)) << " | " << r.iterations << " | "
      << fmt (r.t_bundle, 0) << " / " << fmt (r.t_corr, 0) << " / " << fmt (r.t_flow, 0) << " | " << fmt (r.cpu_flow, 0)
      << " | " << fmt (r.peak_mb, 0) << " | " << (r.failure ? "**yes**" : "no") << " | " << r.note << " |\n";
  return t.str ();
}

/** Draws text with its lower-left corner at pixel (x, y) of an RGB image (FreeType, no OpenGL:
  * the benchmark needs no display). */
void
drawText (vtkImageData* img, int x, int y, const std::string& text, int size = 13, double rotation = 0.0)
{
  vtkNew<vtkTextProperty> prop;
  prop->SetFontSize (size);
  prop->SetColor (0.1, 0.1, 0.1);
  prop->SetOrientation (rotation);
  vtkNew<vtkImageData> glyphs;
  int dims[2] = {0, 0};
  if (!vtkFreeTypeTools::GetInstance ()->RenderString (prop, vtkStdString (text), 72, glyphs.Get (), dims))
    return;
  int ext[6];
  glyphs->GetExtent (ext);
  int size_xy[3];
  img->GetDimensions (size_xy);
  auto* dst = static_cast<unsigned char*> (img->GetScalarPointer ());
  for (int j = ext[2]; j <= ext[3]; ++j)
    for (int i = ext[0]; i <= ext[1]; ++i) {
      const auto* src = static_cast<unsigned char*> (glyphs->GetScalarPointer (i, j, 0));
      const int u = x + i - ext[0], v = y + j - ext[2];
      if (u < 0 || v < 0 || u >= size_xy[0] || v >= size_xy[1])
        continue;
      const double alpha = src[3] / 255.0;
      unsigned char* p = dst + 3 * (v * size_xy[0] + u);
      for (int c = 0; c < 3; ++c)
        p[c] = static_cast<unsigned char> ((1.0 - alpha) * p[c] + alpha * src[c]);
    }
}

/** A small line plot (two series against noise) drawn into an RGB image and written as PNG. */
void
plotPNG (const std::string& path, const std::vector<double>& x, const std::vector<double>& a,
         const std::vector<double>& b)
{
  const int W = 720, H = 460, m = 64;
  vtkNew<vtkImageData> img;
  img->SetDimensions (W, H, 1);
  img->AllocateScalars (VTK_UNSIGNED_CHAR, 3);
  auto* px = static_cast<unsigned char*> (img->GetScalarPointer ());
  std::fill (px, px + 3 * W * H, 255);
  auto put = [&] (int i, int j, int r, int g, int bb) {
    if (i < 0 || j < 0 || i >= W || j >= H)
      return;
    unsigned char* p = px + 3 * (j * W + i);  // VTK rows go up: j = 0 is the bottom
    p[0] = r;
    p[1] = g;
    p[2] = bb;
  };
  double ymax = 1.0;
  for (double v : a)
    if (!std::isnan (v))
      ymax = std::max (ymax, v);
  for (double v : b)
    if (!std::isnan (v))
      ymax = std::max (ymax, v);
  ymax *= 1.1;
  const double xmax = x.empty () ? 1.0 : std::max (1.0, x.back ());
  auto X = [&] (double v) { return m + static_cast<int> ((W - 2 * m) * v / xmax); };
  auto Y = [&] (double v) { return m + static_cast<int> ((H - 2 * m) * v / ymax); };
  // axes and a grid line every 5 mm
  for (int i = m; i < W - m; ++i)
    put (i, m, 0, 0, 0);
  for (int j = m; j < H - m; ++j)
    put (m, j, 0, 0, 0);
  for (double g = 5; g < ymax; g += 5)
    for (int i = m; i < W - m; i += 4)
      put (i, Y (g), 180, 180, 180);
  for (double g = 5; g <= xmax; g += 5)
    for (int j = m; j < H - m; j += 4)
      put (X (g), j, 180, 180, 180);
  auto series = [&] (const std::vector<double>& s, int r, int g, int bb) {
    for (std::size_t k = 0; k + 1 < x.size (); ++k)
    {
      if (std::isnan (s[k]) || std::isnan (s[k + 1]))
        continue;
      const int n = 200;
      for (int t = 0; t <= n; ++t)
      {
        const double u = static_cast<double> (t) / n;
        const int i = X (x[k] + u * (x[k + 1] - x[k])), j = Y (s[k] + u * (s[k + 1] - s[k]));
        for (int di = -1; di <= 1; ++di)
          for (int dj = -1; dj <= 1; ++dj)
            put (i + di, j + dj, r, g, bb);
      }
    }
    for (std::size_t k = 0; k < x.size (); ++k)
      if (!std::isnan (s[k]))
        for (int di = -4; di <= 4; ++di)
          for (int dj = -4; dj <= 4; ++dj)
            put (X (x[k]) + di, Y (s[k]) + dj, r, g, bb);
  };
  series (a, 200, 30, 30);  // red: mean scan->mesh distance
  series (b, 30, 60, 200);  // blue: mean vertex error
  for (double g = 0; g <= xmax + 1e-9; g += 5)
    drawText (img, X (g) - 6, m - 20, std::to_string (static_cast<int> (g)));
  for (double g = 0; g < ymax; g += 5)
    drawText (img, m - 26, Y (g) - 5, std::to_string (static_cast<int> (g)));
  drawText (img, W / 2 - 90, 12, "noise magnitude (mm)", 14);
  drawText (img, 14, H / 2 - 40, "distance (mm)", 14, 90.0);
  drawText (img, m, H - 30, "Fit against noise (paper Figure 10), ama_bouncing full target", 15);
  for (int i = 0; i < 24; ++i)
    for (int dj = -1; dj <= 1; ++dj) {
      put (m + 20 + i, H - m - 14 + dj, 200, 30, 30);
      put (m + 20 + i, H - m - 34 + dj, 30, 60, 200);
    }
  drawText (img, m + 50, H - m - 20, "mean scan -> posed mesh distance");
  drawText (img, m + 50, H - m - 40, "mean vertex error against the clean truth");
  vtkNew<vtkPNGWriter> w;
  w->SetFileName (path.c_str ());
  w->SetInputData (img);
  w->Write ();
}

} // namespace

int
main (int argc, char** argv)
{
  if (find_switch (argc, argv, "-h"))
  {
    print_error ("Syntax is: %s [-data dir] [-out doc/benchmark_pose.md] [-quick]\n", argv[0]);
    print_info ("  Runs the posing pipeline on every case of the data folder (default: ");
    print_value ("%s", AUTOPOSE_DATA_DIR);
    print_info (")\n  and writes the tables (and doc/benchmark_pose_noise.png, the paper's Figure 10).\n"
                "  -quick = only the ground-truth cases and three noise levels\n");
    return 0;
  }
  std::string data = AUTOPOSE_DATA_DIR, out = std::string (AUTOPOSE_SOURCE_DIR) + "/doc/benchmark_pose.md";
  parse_argument (argc, argv, "-data", data);
  parse_argument (argc, argv, "-out", out);
  const bool quick = find_switch (argc, argv, "-quick");
  const bool noise_only = find_switch (argc, argv, "-noise_only");  // only the Figure 10 sweep
  const std::string ab = data + "/ama_bouncing/", aj = data + "/ama_jumping_noise/";
  if (!std::ifstream (ab + "source.obj").good ())
  {
    print_error ("The data folder %s has no ama_bouncing/source.obj (see ../shared/data/README.md; -data dir).\n", data.c_str ());
    return 1;
  }

  std::vector<Case> gt = {
      {"ama_bouncing full (GT corr.)", ab + "source.obj", ab + "whole_target.obj", ab + "whole_target.obj", true},
      {"ama_bouncing partial cloud (GT corr.)", ab + "source.obj", ab + "target_pc.obj", ab + "whole_target.obj", false},
      {"ama_bouncing full", ab + "source.obj", ab + "whole_target.obj", ab + "whole_target.obj"},
      {"ama_bouncing partial mesh", ab + "source.obj", ab + "target_mesh.obj", ab + "whole_target.obj"},
      {"ama_bouncing partial cloud", ab + "source.obj", ab + "target_pc.obj", ab + "whole_target.obj"},
      {"ama_jumping dense noise", aj + "mesh_0000_source.obj", aj + "mesh_0011_target_densenoise03.obj",
       aj + "mesh_0011_target_densenoise03.obj"},
      {"ama_jumping sparse noise", aj + "mesh_0000_source.obj", aj + "mesh_0018_target_sparsenoise005.obj",
       aj + "mesh_0018_target_sparsenoise005.obj"},
  };
  gt[1].ground_truth_correspondences = true;
  std::vector<Case> nogt;
  if (!quick)
  {
    for (const char* f : {"color_mesh_0020.ply", "color_mesh_0050.ply", "color_mesh_0080.ply"})
      nogt.push_back ({std::string ("ama_bouncing_partial ") + f, ab + "source.obj", data + "/ama_bouncing_partial/" + f, ""});
    nogt.push_back ({"single_view_capture target", ab + "source.obj", data + "/single_view_capture/target.obj", ""});
    nogt.push_back ({"default template → ama_bouncing full", "default", ab + "whole_target.obj", ""});
    nogt.push_back ({"default template → ama_jumping source", "default", aj + "mesh_0000_source.obj", ""});
    for (const char* f : {"01.obj", "09.obj", "13.obj", "20.obj"})
      nogt.push_back ({std::string ("default template → bodies_apose/") + f, "default", data + "/bodies_apose/" + f, ""});
    nogt.push_back ({"kinect_person (must refuse)", "default", data + "/kinect_person/person.pcd", ""});
  }

  std::vector<Row> rows_gt, rows_nogt, rows_noise;
  if (noise_only)
    gt.clear ();
  if (noise_only)
    nogt.clear ();
  for (const Case& c : gt)
  {
    print_info ("  %s ...\n", c.name.c_str ());
    rows_gt.push_back (run (c));
    print_info ("%s", table ({rows_gt.back ()}).c_str () + table ({}).size ());
  }
  for (const Case& c : nogt)
  {
    print_info ("  %s ...\n", c.name.c_str ());
    rows_nogt.push_back (run (c));
    print_info ("%s", table ({rows_nogt.back ()}).c_str () + table ({}).size ());
  }
  // Figure 10: Gaussian noise of magnitude (RMS length of the displacement) 0-25 mm on the full
  // ama_bouncing target, ground-truth correspondences so that only the deformation is measured.
  std::vector<double> levels = quick ? std::vector<double>{0, 10, 25} : std::vector<double>{0, 5, 10, 15, 20, 25};
  std::vector<double> fit_mean, vertex_mean;
  for (double mm : levels)
  {
    Case c{"noise " + fmt (mm, 0) + " mm", ab + "source.obj", ab + "whole_target.obj", ab + "whole_target.obj", true, mm};
    print_info ("  %s ...\n", c.name.c_str ());
    rows_noise.push_back (run (c));
    fit_mean.push_back (rows_noise.back ().s_mean);
    vertex_mean.push_back (rows_noise.back ().v_mean);
  }
  const std::string png = out.substr (0, out.find_last_of ('.')) + "_noise.png";
  plotPNG (png, levels, fit_mean, vertex_mean);

  int failures = 0, total = 0;
  for (const auto* rows : {&rows_gt, &rows_nogt})
    for (const Row& r : *rows)
      if (r.name.find ("must refuse") == std::string::npos)
      {
        ++total;
        failures += r.failure ? 1 : 0;
      }
  std::ostringstream md;
  md << "# Posing benchmark (autopose_benchmark_pose)\n\n"
     << "Generated by `autopose_benchmark_pose" << (quick ? " -quick" : "") << "` on this machine (2 cores; wall times grow with "
     << "the machine's load, the flow CPU column is the process CPU time of the gradient flow). Template bundles come from the cache when present (bundle column ≈ 0 then).\n"
     << "Vertex error: posed template vertex i against truth vertex i (the jumping targets carry their noise). "
     << "scan→mesh: every scan point to the posed template's surface. Failure: mean vertex error > 30 mm or "
     << "mean scan→mesh > 10 mm. 'GT corr.' = 60 ground-truth vertex pairs instead of the extrema "
     << "correspondences (posing measured alone).\n\n"
     << "## Cases with ground truth\n\n" << table (rows_gt) << "\n## Cases without ground truth\n\n"
     << table (rows_nogt) << "\nFailures: " << failures << " of " << total << " cases.\n\n"
     << "## Figure 10 of the paper: fit against noise\n\n"
     << "Gaussian noise (RMS displacement length as given) added to every point of the full ama_bouncing target; "
     << "ground-truth correspondences. Plot: `" << png.substr (png.find_last_of ('/') + 1)
     << "` (red: mean scan→mesh distance, blue: mean vertex error against the clean truth; x: noise mm, "
     << "grid every 5 mm).\n\n"
     << table (rows_noise);
  std::ofstream f (out);
  f << md.str ();
  if (!f)
  {
    print_error ("Cannot write %s\n", out.c_str ());
    return 1;
  }
  print_info ("%s", md.str ().c_str ());
  print_highlight ("Wrote ");
  print_value ("%s", out.c_str ());
  print_info (" and ");
  print_value ("%s\n", png.c_str ());
  return 0;
}
