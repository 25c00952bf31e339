#pragma once

#include <string>

namespace autopose {

/** \brief The length unit of an input, for reports in millimetres. The library itself works in
  * the input's units; only reports convert. \ingroup common */
struct LengthUnit
{
  std::string name = "m";     ///< "m", "mm", "cm" or "units" (unknown)
  double to_millimetres = 1000.0; ///< multiply an input length by this to get mm
};

/** \brief Parses "m", "cm", "mm" (case-insensitive); throws InputError naming the option
  * otherwise. */
LengthUnit
parseLengthUnit (const std::string& name, const std::string& option = "-unit");

/** \brief Guesses the unit of a human body from its height (largest bounding-box extent):
  * 1–2.5 → m, 100–250 → cm, 1000–2500 → mm, else "units" (reported as is, factor 1). */
LengthUnit
guessLengthUnit (double body_height);

/** \brief "12.3 mm" (or "0.0123 units" when the unit is unknown). */
std::string
formatLength (double length, const LengthUnit& unit, int precision = 1);

} // namespace autopose
