#include <autopose/common/exceptions.h>
#include <autopose/common/units.h>

#include <algorithm>
#include <cctype>
#include <iomanip>
#include <sstream>

namespace autopose {

LengthUnit
parseLengthUnit (const std::string& name, const std::string& option)
{
  std::string lower = name;
  std::transform (lower.begin (), lower.end (), lower.begin (),
                  [] (unsigned char c) { return static_cast<char> (std::tolower (c)); });
  if (lower == "m")
    return {"m", 1000.0};
  if (lower == "cm")
    return {"cm", 10.0};
  if (lower == "mm")
    return {"mm", 1.0};
  throw InputError ("option " + option + ": unknown length unit '" + name + "' (expected m, cm or mm)");
}

LengthUnit
guessLengthUnit (double body_height)
{
  // Adult and child heights span about 1 to 2.5 m; outside every range the unit is unknown
  // (e.g. bodies_apose/13.obj, 0.17 units tall) and lengths are reported as they are.
  if (body_height >= 1.0 && body_height <= 2.5)
    return {"m", 1000.0};
  if (body_height >= 100.0 && body_height <= 250.0)
    return {"cm", 10.0};
  if (body_height >= 1000.0 && body_height <= 2500.0)
    return {"mm", 1.0};
  return {"units", 1.0};
}

std::string
formatLength (double length, const LengthUnit& unit, int precision)
{
  std::ostringstream s;
  if (unit.name == "units")
    s << std::setprecision (std::max (precision, 1) + 2) << length << " units";
  else
    s << std::fixed << std::setprecision (precision) << length * unit.to_millimetres << " mm";
  return s.str ();
}

} // namespace autopose
