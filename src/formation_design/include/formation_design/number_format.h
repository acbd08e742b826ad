// Exact, fast number text for the design file: the shortest decimal that reads back as the same double.
#ifndef FORMATION_DESIGN_NUMBER_FORMAT_H
#define FORMATION_DESIGN_NUMBER_FORMAT_H

#include <optional>
#include <string>
#include <string_view>

namespace formation_design
{
/// Appends the shortest round-trip decimal of a finite `value`, always with a '.' in the mantissa so that
/// YAML 1.1 readers (PyYAML) see a float: 3 -> "3.0", 1e-05 -> "1.0e-05". Non-finite values are written as
/// YAML's .nan / .inf / -.inf (the reader refuses them).
void appendNumber(std::string* out, double value);
std::string formatNumber(double value);

/// Parses a YAML float or integer scalar exactly (std::from_chars): "1.5", "-2", "+3.0e-2", ".5".
/// Returns nothing for anything else, including the YAML spellings of NaN and infinity.
std::optional<double> parseNumber(std::string_view text);

/// True for the YAML spellings of NaN and infinity (.nan, .inf, -.Inf, ...).
bool isNonFiniteSpelling(std::string_view text);

}  // namespace formation_design

#endif  // FORMATION_DESIGN_NUMBER_FORMAT_H
