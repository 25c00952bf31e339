#pragma once
// autopose_pose's batch mode: many scans posed to one template, loaded once
// (autopose_pose [template|default] scans... -o outdir).

#include <autopose/surface/template_bundle.h>

#include "pose_tool_arguments.h"

#include <string>
#include <vector>

namespace autopose {
namespace tools {

/** The batch options' help lines (printed by autopose_pose -h). */
const char*
batchHelpText ();

/** The options only the batch mode takes (checkCommandLine): with a value, and switches. */
std::vector<std::string>
batchOptionsWithValue ();
std::vector<std::string>
batchSwitches ();

/** The first batch-only option given without -o ("" when none), e.g. "-shard". */
std::string
batchOptionWithoutOutdir (int argc, char** argv);

/** Reads the batch mode's command line into a (positional: the template, then the scans): expands
  * the scans, selects -frames and -shard, names the outputs, makes the output folder and checks
  * every output before any work. false (message printed) when it is wrong.
  * \throws InputError from the expansion of the scans (a missing file, a pattern matching nothing) */
bool
parseBatchArguments (int argc, char** argv, const std::vector<std::string>& positional, ToolArguments& a);

/** Poses scans[first, last) in order to their outputs with the bundle built once; skips a scan whose
  * output exists (unless -redo); a refused or failed scan is reported and the batch goes on. One
  * JSON line per scan in a.report_path (batch/jsonl_report.h), one result line per scan on stdout,
  * the progress line on stderr.
  * \return 0 when every scan was posed (or skipped), 1 when one was refused or failed, else 3 when
  *         one was posed but uncertain */
int
runPoseBatch (const ToolArguments& a, const TemplateBundle& bundle);

} // namespace tools
} // namespace autopose
