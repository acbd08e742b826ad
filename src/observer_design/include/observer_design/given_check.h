// Checking given (e.g. published) observers against (20)-(22), including a search for the state and
// measurement orderings under which the printed matrices are consistent, and single-entry corrections of K.
#ifndef OBSERVER_DESIGN_GIVEN_CHECK_H
#define OBSERVER_DESIGN_GIVEN_CHECK_H

#include <observer_design/model.h>
#include <observer_design/numerics.h>
#include <observer_design/spec.h>

#include <string>
#include <vector>

namespace observer_design
{
/// One reading of the printed matrices: printed column c of L acts on state state_order[c], printed column c of
/// G and W acts on measured signal output_order[c] (0 = theta_bar_i, 1 + f = h_{f+1}).
struct OrderingInterpretation
{
  std::vector<int> state_order;
  std::vector<int> output_order;
  int equivalent_orderings = 1;  ///< orderings giving identical matrices (e.g. permuting zero columns of L)
  std::string description;       ///< "S = (h_1, h_2, theta_i, theta_j), y_i = (h_1, h_2, theta_i)"
  std::string relative_key;      ///< the description in robot-relative names, to compare across robots
  FunctionalObserver observer;   ///< the matrices re-read in the model's ordering (E inferred if not given)
  ObserverResiduals residuals;
  bool exact = false;  ///< (20)-(22) within the printing tolerance
  /// If (22) fails: the least-squares K given L, W and the single entry it changes (row, col 0-based).
  bool k_corrected = false;
  int k_row = -1, k_col = -1;
  double k_printed = 0.0, k_corrected_value = 0.0;
  std::vector<std::string> alternative_corrections;  ///< other single entries that would also zero (22)
  double residual_22_corrected = 0.0;
};

struct RobotGivenCheck
{
  FunctionalObserver stated;  ///< as printed, in the model's ordering; E as used for the closed loop
  std::string e_source;       ///< "given", or how E was inferred
  ObserverResiduals stated_residuals;
  bool stated_exact = false;
  int orderings_searched = 0;
  bool search_skipped = false;
  std::vector<OrderingInterpretation> consistent;  ///< interpretations where (20) and (21) hold
};

struct GivenCheckResult
{
  std::vector<RobotGivenCheck> robots;
  bool stated_exact = false;           ///< every robot exact in the stated ordering
  ClosedLoop stated_loop;              ///< the closed loop with the observers as stated
  bool common_interpretation = false;  ///< one robot-relative reading consistent for all robots
  std::string common_description;
  bool corrected_exact = false;  ///< that reading (with K corrections) satisfies (20)-(22) for all robots
  ClosedLoop corrected_loop;
  std::vector<FunctionalObserver> corrected;  ///< per robot, in the model's ordering
  std::string findings;                       ///< human-readable summary for the report
};

/// Relative tolerance for printed matrices (4-5 significant digits).
constexpr double PRINTED_TOLERANCE = 1e-3;

GivenCheckResult checkGivenObservers(const PlatoonModel& model, const Matrix& F, const std::vector<std::string>& robots,
                                     const std::vector<GivenObserver>& given);

}  // namespace observer_design

#endif  // OBSERVER_DESIGN_GIVEN_CHECK_H
