// The design pipeline behind design_formation: model, structural checks, global F, observers, verification.
//
//   DesignOutcome outcome = designFormation(spec);
//   if (outcome.status == DesignStatus::SUCCESS) write(writeDesign(outcome.design));
//   std::cerr << fullReport(outcome);  // report.h
//
// A design whose closed loop is not stable is never a success.
#ifndef OBSERVER_DESIGN_PIPELINE_H
#define OBSERVER_DESIGN_PIPELINE_H

#include <observer_design/design_file.h>
#include <observer_design/given_check.h>
#include <observer_design/model.h>
#include <observer_design/numerics.h>
#include <observer_design/spec.h>

#include <string>
#include <vector>

namespace observer_design
{
enum class DesignStatus
{
  SUCCESS,
  INVALID_SPEC,  ///< the spec breaks a rule only visible once the model exists (e.g. a size)
  INFEASIBLE     ///< well-formed, but no acceptable design exists (the reason says why)
};

/// design_formation's exit codes (documented in --help).
enum ExitCode
{
  EXIT_OK = 0,
  EXIT_USAGE = 1,
  EXIT_INVALID_SPEC = 2,
  EXIT_INFEASIBLE = 3,
  EXIT_IO_ERROR = 4,
  EXIT_INTERNAL_ERROR = 5
};

struct StageTiming
{
  std::string stage;
  double seconds = 0.0;
};

struct RobotStructure
{
  int rank_CB = 0;  ///< rank(C_i B_ri)
  int rank_B = 0;   ///< rank(B_ri)
  bool matching = false;
  bool zeros_ok = false;
  ComplexVector zeros;  ///< invariant zeros of (A, B_ri, C_i)
  std::string zeros_message;
};

struct RobotDesign
{
  ObserverResult result;              ///< the observer kept
  std::vector<std::string> attempts;  ///< every method tried, with its outcome
  ComplexVector poles;                ///< eig(E_i)
};

struct DesignOptions
{
  int max_rank_test_robots = 12;  ///< Anderson-Clements rank test up to this N, random gains beyond
  unsigned seed = 1;              ///< random gains (fixed modes) and approximate starts
  int approximate_starts = 10;
};

struct DesignOutcome
{
  DesignStatus status = DesignStatus::INFEASIBLE;
  std::string reason;  ///< why it failed (empty on success)

  std::string name;
  std::vector<std::string> robots;
  std::string platoon_description;
  int n = 0, k = 0, m = 0;
  int rank_B = -1;
  int controllability_rank = -1;
  bool fixed_modes_checked = false;
  std::string fixed_modes_message;
  ComplexVector fixed_modes;
  std::vector<RobotStructure> structure;

  std::string controller_method;
  std::string controller_message;
  ComplexVector controller_eigenvalues;   ///< eig(A + B F)
  double expected_poles_distance = -1.0;  ///< < 0: not checked

  std::string observer_method;
  std::vector<RobotDesign> observers;
  bool given_checked = false;
  GivenCheckResult given_check;

  bool verified = false;
  ClosedLoop closed_loop;
  double exact_spectrum_distance = -1.0;  ///< eig(M_cl) vs eig(A+BF) U eig(E_i); < 0: not applicable

  std::vector<StageTiming> timings;
  double total_seconds = 0.0;
  Design design;  ///< complete only on success

  /// A track's mode outcomes: one per (shape, arc curvature), designed after the straight-path one (this one).
  std::vector<DesignOutcome> track_modes;
  std::string mode_shape;       ///< a track mode: its shape ("" for the straight-path design)
  double mode_curvature = 0.0;  ///< a track mode: its curvature [1/m]
};

/// Tolerances of the acceptance checks.
constexpr double EXPECTED_POLES_TOLERANCE = 1e-3;  ///< a given F may be printed to 4 decimals
constexpr double EXACT_SPECTRUM_TOLERANCE = 1e-8;  ///< eig(M_cl) = eig(A+BF) U eig(E_i) for exact designs
constexpr double MODEL_CLOSURE_TOLERANCE = 1e-9;   ///< ||A T - T A_x|| relative: S closes on an arc

/// Runs the whole design. Never throws for bad numbers; the status and reason say what went wrong.
DesignOutcome designFormation(const FormationSpec& spec, const DesignOptions& options = DesignOptions());

}  // namespace observer_design

#endif  // OBSERVER_DESIGN_PIPELINE_H
