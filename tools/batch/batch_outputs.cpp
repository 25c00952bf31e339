#include "batch/batch_outputs.h"

#include <autopose/common/exceptions.h>

#include <filesystem>
#include <map>

namespace autopose {
namespace tools {

namespace fs = std::filesystem;

std::vector<std::string>
outputPathsIn (const std::string& outdir, const std::vector<std::string>& inputs, const std::string& suffix)
{
  std::vector<std::string> outputs;
  std::map<std::string, std::string> first_input;  // output -> the input that writes it
  for (const std::string& input : inputs) {
    const std::string output = (fs::path (outdir) / (fs::path (input).stem ().string () + suffix)).string ();
    const auto [it, fresh] = first_input.emplace (output, input);
    if (!fresh)
      throw InputError ("'" + it->second + "' and '" + input + "' would both be written to '" + output +
                        "' (same file name): rename one, or pose them in two runs with two -o folders");
    outputs.push_back (output);
  }
  return outputs;
}

bool
outputsDone (const std::vector<std::string>& outputs)
{
  std::error_code ec;
  for (const std::string& output : outputs)
    if (output.empty () || !fs::is_regular_file (output, ec) || fs::file_size (output, ec) == 0 || ec)
      return false;
  return !outputs.empty ();
}

void
makeOutputFolder (const std::string& outdir)
{
  std::error_code ec;
  fs::create_directories (outdir, ec);
  if (!fs::is_directory (outdir, ec))
    throw FileError ("-o '" + outdir + "': not a folder and cannot be made one" + (ec ? " (" + ec.message () + ")" : std::string ()));
}

} // namespace tools
} // namespace autopose
