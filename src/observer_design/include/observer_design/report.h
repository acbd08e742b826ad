// The human-readable text of a design outcome: the full report (design_formation --report), the one-line
// summary, and the compact spectrum notation both use.
//
//   const DesignOutcome outcome = designFormation(spec);
//   std::cerr << fullReport(outcome);
#ifndef OBSERVER_DESIGN_REPORT_H
#define OBSERVER_DESIGN_REPORT_H

#include <observer_design/numerics.h>
#include <observer_design/pipeline.h>

#include <string>

namespace observer_design
{
/// Human report in the spirit of Ceres' Solver::Summary::FullReport.
std::string fullReport(const DesignOutcome& outcome);

/// One line: status, sizes, closed-loop abscissa, total time.
std::string briefReport(const DesignOutcome& outcome);

/// Formats a spectrum compactly: conjugate pairs as a +/- bi, repeated values as v (xk).
std::string formatSpectrum(const ComplexVector& values, int max_items = 24);

}  // namespace observer_design

#endif  // OBSERVER_DESIGN_REPORT_H
