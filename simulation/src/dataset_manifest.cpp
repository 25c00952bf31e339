#include <autopose/common/exceptions.h>
#include <autopose/simulation/dataset_manifest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace autopose {

namespace {
const char* const kColumns = "name\tpose\tshape\tcameras\tnoise\tsigma_m\tpoints\tcloud\tposed_mesh\tground_truth\tmotion";
} // namespace

void
saveDatasetManifest (const std::string& path, const std::vector<DatasetCase>& cases)
{
  const std::string tmp = path + ".tmp";
  FILE* f = std::fopen (tmp.c_str (), "wb");
  if (!f)
    throw FileError ("saveDatasetManifest: cannot open '" + tmp + "' for writing");
  std::fprintf (f, "# autopose dataset manifest v1 (doc/simulation.md); paths relative to this file\n%s\n", kColumns);
  for (const auto& c : cases) {
    std::fprintf (f, "%s\t%s\t%s\t%s\t%s\t%.17g\t%zu\t%s\t%s\t%s\t", c.name.c_str (), c.pose.c_str (), c.shape.c_str (),
                  c.cameras.c_str (), c.noise.c_str (), c.sigma, c.points, c.cloud.c_str (), c.posed_mesh.c_str (),
                  c.ground_truth.c_str ());
    const Eigen::Matrix4d m = c.motion.matrix ();
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k)
        std::fprintf (f, r + k == 0 ? "%.17g" : " %.17g", m (r, k));
    std::fprintf (f, "\n");
  }
  const bool ok = std::fflush (f) == 0 && !std::ferror (f);
  std::fclose (f);
  if (!ok || std::rename (tmp.c_str (), path.c_str ()) != 0) {
    std::remove (tmp.c_str ());
    throw FileError ("saveDatasetManifest: cannot write '" + path + "'");
  }
}

std::vector<DatasetCase>
loadDatasetManifest (const std::string& path)
{
  std::ifstream in (path);
  if (!in)
    throw FileError ("loadDatasetManifest: cannot open '" + path +
                     "' (make it with: autopose_make_dataset <out_dir>)");
  std::vector<DatasetCase> cases;
  std::string line;
  std::size_t lineno = 0;
  bool header = false;
  while (std::getline (in, line)) {
    ++lineno;
    if (line.empty () || line[0] == '#')
      continue;
    if (!header) {
      if (line != kColumns)
        throw FileError ("loadDatasetManifest: '" + path + "' line " + std::to_string (lineno) +
                         ": expected the column header '" + kColumns + "'");
      header = true;
      continue;
    }
    std::vector<std::string> fields;
    std::stringstream ls (line);
    std::string field;
    while (std::getline (ls, field, '\t'))
      fields.push_back (field);
    if (fields.size () != 11)
      throw FileError ("loadDatasetManifest: '" + path + "' line " + std::to_string (lineno) + ": expected 11 tab-separated fields, found " +
                       std::to_string (fields.size ()));
    DatasetCase c;
    c.name = fields[0];
    c.pose = fields[1];
    c.shape = fields[2];
    c.cameras = fields[3];
    c.noise = fields[4];
    c.cloud = fields[7];
    c.posed_mesh = fields[8];
    c.ground_truth = fields[9];
    std::istringstream num (fields[5] + " " + fields[6]);
    std::istringstream mot (fields[10]);
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity ();
    bool ok = static_cast<bool> (num >> c.sigma >> c.points);
    for (int r = 0; r < 3 && ok; ++r)
      for (int k = 0; k < 4 && ok; ++k)
        ok = static_cast<bool> (mot >> m (r, k));
    if (!ok)
      throw FileError ("loadDatasetManifest: '" + path + "' line " + std::to_string (lineno) +
                       ": bad sigma, point count or motion (12 numbers, 3 x 4 row-major)");
    c.motion.matrix () = m;
    cases.push_back (c);
  }
  if (!header)
    throw FileError ("loadDatasetManifest: '" + path + "' has no column header; not a manifest");
  return cases;
}

} // namespace autopose
