#pragma once
// What `autopose_benchmark_motion -dump dir` writes and its readers read back (tools only): the
// file names of a case, the columns of readings.csv, cases.csv, and the two helpers their tables
// share (medians over finite values, fixed-point cells).
//
// readings.csv, one row per posed reading of a case (comma-separated, no header):
//   0 case name, 1 reading index, 2 hypothesis kind, 3 swap mask, 4 kept (1/0), 5 choice score,
//   6 verification score, 7 elastic energy, 8 scan->mesh mean, 9 scan covered, 10 near-miss share,
//   11 supported share, 12 normal agreement, 13 vertex error mean (mm), 14 judged ("right" or the
//   kind of wrong), 15 pose confidence, 16 uncertain (1/0), 17-18 the race's checkpoint scores.
// cases.csv, one row per posed case: case name, outcome (right, uncertain, refused, WRONG).
// Files of a case: <fileName>_scan.pcd, <fileName>_truth.ply, <fileName>_reading<index>.ply.

#include <autopose/common/exceptions.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace autopose {
namespace tools {

/** The columns every readings.csv row has (the race's checkpoint scores may follow). */
constexpr std::size_t kReadingsColumns = 17;

/** File-name form of a case name: every character but letters, digits, '_' and '-' becomes '_'. */
inline std::string
dumpFileName (std::string name)
{
  for (char& ch : name)
    if (!std::isalnum (static_cast<unsigned char> (ch)) && ch != '_' && ch != '-')
      ch = '_';
  return name;
}

/** One row of readings.csv (the columns the readers use). */
struct DumpedReading
{
  std::string name, kind, why;
  int index = 0, swap_mask = 0;
  bool chosen = false, uncertain = false;
  double elastic = 0.0, vertex_mm = NAN, confidence = NAN;
};

/** Every row of <dir>/readings.csv; a row with fewer than kReadingsColumns cells is skipped.
  * \throws InputError naming the file when it cannot be read */
inline std::vector<DumpedReading>
readDumpedReadings (const std::string& dir)
{
  const std::string path = dir + "/readings.csv";
  std::ifstream in (path);
  if (!in)
    throw InputError ("Cannot read '" + path + "' (give the folder of autopose_benchmark_motion -dump).");
  std::vector<DumpedReading> rows;
  std::string line;
  while (std::getline (in, line))
  {
    std::vector<std::string> f;
    std::stringstream ss (line);
    std::string cell;
    while (std::getline (ss, cell, ','))
      f.push_back (cell);
    if (f.size () < kReadingsColumns)
      continue;
    DumpedReading r;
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

/** <dir>/cases.csv: case name -> outcome.
  * \throws InputError naming the file when it cannot be read */
inline std::map<std::string, std::string>
readDumpedOutcomes (const std::string& dir)
{
  std::ifstream in (dir + "/cases.csv");
  if (!in)
    throw InputError ("Cannot read '" + dir + "/cases.csv' (autopose_benchmark_motion -dump writes it).");
  std::map<std::string, std::string> outcomes;
  std::string line;
  while (std::getline (in, line))
    if (line.find (',') != std::string::npos)
      outcomes[line.substr (0, line.rfind (','))] = line.substr (line.rfind (',') + 1);
  return outcomes;
}

/** The median of the finite values (NaN when there is none). */
inline double
finiteMedian (std::vector<double> v)
{
  v.erase (std::remove_if (v.begin (), v.end (), [] (double x) { return !std::isfinite (x); }), v.end ());
  if (v.empty ())
    return NAN;
  std::sort (v.begin (), v.end ());
  return v.size () % 2 ? v[v.size () / 2] : 0.5 * (v[v.size () / 2 - 1] + v[v.size () / 2]);
}

/** A table cell: v with `precision` decimals, "-" when v is not finite. */
inline std::string
fixedCell (double v, int precision)
{
  if (!std::isfinite (v))
    return "-";
  char b[32];
  std::snprintf (b, sizeof (b), "%.*f", precision, v);
  return b;
}

} // namespace tools
} // namespace autopose
