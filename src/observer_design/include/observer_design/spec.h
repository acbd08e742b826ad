// Formation spec (input of design_formation, docs/spec_format.md): data and strict parsing.
//
// Parsing never throws. Every error names the key path, the offending value and the rule it breaks, and
// points to the format's documentation, e.g.
//   nominal_speed: -0.25 is invalid: must be > 0 (linearisation speed a [m/s]) (see docs/spec_format.md)
// Unknown keys are errors everywhere except under `scenario`, which is copied verbatim into the design.
#ifndef OBSERVER_DESIGN_SPEC_H
#define OBSERVER_DESIGN_SPEC_H

#include <observer_design/formation_types.h>

#include <complex>
#include <string>
#include <vector>

namespace observer_design
{
/// The spec format's documentation (in the repository), named by every parse error and by --help.
constexpr const char* SPEC_FORMAT_DOCUMENT = "docs/spec_format.md";

enum class ControllerMethod
{
  LQR,
  POLES,
  GIVEN
};

struct ControllerSpec
{
  ControllerMethod method = ControllerMethod::LQR;
  Vector q_diagonal;                                 ///< n weights of the state (a scalar q is expanded)
  std::vector<std::array<double, 2>> r;              ///< per robot, weights of (v_bar, omega)
  std::vector<std::complex<double>> poles;           ///< POLES: n poles, closed under conjugation
  Matrix F;                                          ///< GIVEN: 2N x n
  std::vector<std::complex<double>> expected_poles;  ///< optional with any method (empty: not checked)
};

enum class ObserverMethod
{
  AUTO,
  EXACT,
  APPROXIMATE,
  GIVEN
};

/// A published or hand-made observer to be checked (observer method `given`). E may be absent (empty with
/// has_E false): the paper never prints it, so the check infers it.
struct GivenObserver
{
  bool has_E = false;
  Matrix E, L, G, K, W;
};

struct ObserverSpec
{
  ObserverMethod method = ObserverMethod::AUTO;
  std::vector<std::complex<double>> extra_poles;  ///< offered besides the invariant zeros
  std::string given_source;                       ///< GIVEN: resolved file path, or "inline"
  std::vector<GivenObserver> given;               ///< GIVEN: one per robot, robot order
};

struct FormationSpec
{
  std::string name;
  std::vector<std::string> robots;
  double nominal_speed = 0.0;  ///< a [m/s]
  double path_heading = 0.0;   ///< b [rad]
  PlatoonFunctions platoon_functions;
  std::vector<Shape> shapes;
  ControllerSpec controller;
  ObserverSpec observer;
  Limits limits;
  std::string scenario_yaml;  ///< the `scenario` section re-emitted as YAML; empty when absent
  ScenarioInfo scenario;      ///< its parsed view (formation_design's reader): initial poses, schedule, track
  std::string source_path;    ///< where the spec was read from ("" for text)

  int numRobots() const { return static_cast<int>(robots.size()); }
  /// Number of platoon functions k (generated: 2N - 1; explicit: rows of H).
  int numFunctions() const;
  /// State dimension n = N + k.
  int stateDimension() const { return numRobots() + numFunctions(); }
};

enum class SpecStatus
{
  OK,
  INVALID,  ///< malformed YAML or a rule broken
  IO_ERROR  ///< the spec or a file it references cannot be read
};

struct SpecParseResult
{
  SpecStatus status = SpecStatus::INVALID;
  FormationSpec spec;
  std::vector<std::string> errors;  ///< one line each, "path: value is invalid: rule (see docs/spec_format.md)"

  bool ok() const { return status == SpecStatus::OK; }
  /// All errors, one per line.
  std::string errorText() const;
};

/// Parses spec text. `base_dir` resolves relative file references (observer `file`).
SpecParseResult parseSpecText(const std::string& yaml_text, const std::string& base_dir = ".");

/// Reads and parses a spec file (IO_ERROR when it cannot be read).
SpecParseResult parseSpecFile(const std::string& path);

/// Parses a given-observers document (map robot -> {L, G, K, W, optional E}) against the spec's robots and
/// sizes. Used by `observer: {method: given, file: ...}` and by `design_formation --check-observers`.
/// Appends errors prefixed by `path_prefix`; returns false on any error.
bool parseGivenObserversFile(const std::string& path, const FormationSpec& spec, const std::string& path_prefix,
                             std::vector<GivenObserver>* observers, std::vector<std::string>* errors, bool* io_error);

const char* toString(ControllerMethod method);
const char* toString(ObserverMethod method);

}  // namespace observer_design

#endif  // OBSERVER_DESIGN_SPEC_H
