#pragma once
// The per-item report of a batch or sequence run: JSON lines, one object a line, each appended with
// a single write so that an interrupted run (or several processes appending to one report on a
// local disk) loses at most the line of the item in flight.
//
//   {"input":"scans/s01.pcd","output":"out/s01.ply","status":"posed","time_s":4.21,"fit_mm":3.1,
//    "confidence":0.87,"warnings":[]}

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace autopose {
namespace tools {

/** \brief One item's line. Unknown numbers are NaN and written as null. */
struct ReportItem
{
  std::string input;   ///< the scan or frame
  std::string output;  ///< the posed mesh (empty when nothing was written)
  /** "posed", "uncertain" (written with a warning), "refused" (nothing written, a reason in
    * warnings), "failed" (an error: its message in warnings), "skipped" (done by an earlier run). */
  std::string status;
  double time_s = std::numeric_limits<double>::quiet_NaN ();      ///< wall time of the item, s
  double fit_mm = std::numeric_limits<double>::quiet_NaN ();      ///< scan -> posed mesh mean distance, mm
  double confidence = std::numeric_limits<double>::quiet_NaN ();  ///< pose confidence, 0..1
  std::vector<std::string> warnings;
  /** Further fields in this order after the fixed ones, e.g. {"mode", "tracked"} (text) ... */
  std::vector<std::pair<std::string, std::string>> text_fields;
  /** ... and numbers, e.g. {"frame", 12} (NaN: null). */
  std::vector<std::pair<std::string, double>> number_fields;
};

/** \brief The JSON text of a string (quoted, with \" \\ \n \t and control characters escaped). */
std::string
jsonString (const std::string& text);

/** \brief The line of an item: one JSON object and '\n'. Numbers with 6 significant digits. */
std::string
reportLine (const ReportItem& item);

/** \brief Appends report lines to a file (created when missing; an existing report is continued,
  * as a rerun that skips done items does). Each line is one write(2) on an O_APPEND descriptor,
  * then fdatasync: a line is in the file whole or not at all. A last line left without its '\n' by
  * a killed run is ended first, so it spoils no following line. */
class JsonLinesReport
{
public:
  /** \throws FileError naming the path when it cannot be opened for appending */
  explicit JsonLinesReport (const std::string& path);
  ~JsonLinesReport ();
  JsonLinesReport (const JsonLinesReport&) = delete;
  JsonLinesReport& operator= (const JsonLinesReport&) = delete;

  /** \throws FileError when the line cannot be written (disk full...) */
  void
  append (const ReportItem& item);

  const std::string&
  path () const
  {
    return path_;
  }

private:
  std::string path_;
  int fd_ = -1;
};

} // namespace tools
} // namespace autopose
