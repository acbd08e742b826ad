// Internal: number formatting shared by the report and the pipeline's failure reasons.
#ifndef OBSERVER_DESIGN_REPORT_TEXT_H
#define OBSERVER_DESIGN_REPORT_TEXT_H

#include <observer_design/formation_types.h>

#include <complex>
#include <string>

namespace observer_design
{
namespace internal
{
/// %g with `digits` significant digits; magnitudes below 1e-300 print as 0 (no denormal noise, no "-0").
std::string formatNumber(double value, int digits = 6);

/// A real number, or "re + imi" / "re - imi".
std::string formatComplexNumber(std::complex<double> value);

/// The platoon functions in one phrase: "explicit H" or "generated, tree chain, alpha 0.2 m, beta 0.5 m".
std::string describePlatoonFunctions(const PlatoonFunctions& functions);

}  // namespace internal
}  // namespace observer_design

#endif  // OBSERVER_DESIGN_REPORT_TEXT_H
