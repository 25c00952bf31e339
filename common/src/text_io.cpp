#include <autopose/common/text_io.h>

#include "file_checks.h"

#include <fstream>

namespace autopose {

void
saveTextFile (const std::string& path, const std::string& text)
{
  detail::writeAtomically (path, [&] (const std::string& temp) {
    std::ofstream out (temp, std::ios::binary);
    out << text;
    out.close ();
    return static_cast<bool> (out);
  });
}

void
writeFileAtomically (const std::string& path, const std::function<bool (const std::string&)>& write_temp)
{
  detail::writeAtomically (path, write_temp);
}

} // namespace autopose
