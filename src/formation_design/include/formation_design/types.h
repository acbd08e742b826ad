// The types of a formation design, shared by the design tool (observer_design), the runtime
// (formation_control) and the simulator (amigobot_sim): one definition of each (docs/design_file.md).
// Plain data on Eigen; no ROS, no SLICOT.
#ifndef FORMATION_DESIGN_TYPES_H
#define FORMATION_DESIGN_TYPES_H

#include <formation_design/track.h>

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace formation_design
{
using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;
using ComplexVector = Eigen::VectorXcd;

/// The AmigoBot's swing radius [m]: the simulator's collisions and sonar echoes, the broadcaster's markers and
/// the tests' no-overlap bound all use it.
constexpr double AMIGOBOT_RADIUS = 0.18;

/// Actuation limits of every robot. Defaults: the AmigoBot's absolute maxima and ARIA's fallback
/// accelerations, which the simulator also uses.
struct Limits
{
  double max_linear_speed = 1.0;                    ///< [m/s]
  double max_angular_speed = 300.0 * M_PI / 180.0;  ///< [rad/s] (300 deg/s)
  double max_linear_acceleration = 0.3;             ///< [m/s^2]
  double max_angular_acceleration = 1.75;           ///< [rad/s^2] (about 100 deg/s^2)
};

/// A planar pose in the map frame.
struct Pose2D
{
  double x = 0.0;      ///< [m]
  double y = 0.0;      ///< [m]
  double theta = 0.0;  ///< [rad]
};

/// One named formation shape: per robot, the offsets (p along-track, q cross-track) [m] in the formation frame.
struct Shape
{
  std::string name;
  Matrix offsets;  ///< N x 2
};

/// Platoon-level functions h = H [xi - p; eta - q; theta_bar], generated from a spanning tree or explicit.
struct PlatoonFunctions
{
  bool generated = true;
  std::string tree = "chain";             ///< generated only: "chain", "star" or "edges"
  std::vector<std::array<int, 2>> edges;  ///< generated only: 0-based tree edges (i, j) giving rows e_i - e_j
  double alpha = 0.0;                     ///< generated only: along-track heading coupling [m]
  double beta = 0.0;                      ///< generated only: cross-track look-ahead [m]
  Matrix H;                               ///< k x 3N, always filled in a design
};

/// One `scenario.schedule` entry: at time t [s] switch to `shape` and/or to the path heading `heading` [rad].
struct ScheduleEntry
{
  double time = 0.0;
  std::optional<std::string> shape;
  std::optional<double> heading;
};

/// What the runtime, the simulator and the tests use of a spec's `scenario` block (absent keys stay empty
/// or zero). The block itself is kept verbatim in Design::scenario_yaml.
struct ScenarioInfo
{
  std::vector<Pose2D> initial_poses;  ///< empty, or one per robot
  std::vector<ScheduleEntry> schedule;
  double duration = 0.0;     ///< [s]
  double settle_time = 0.0;  ///< [s]
  /// `scenario.world` as written ("" when absent: an empty world): a world name in amigobot_sim's
  /// config/worlds/ or a path; amigobot_sim resolves it (amigobot_sim/scenario.h, resolveWorldPath).
  std::string world;
  /// `scenario.track` as written (absent: the formation follows straight path segments with the schedule's
  /// headings). Checked at read time: Track::build(*track) succeeds, and no schedule entry has a `heading`.
  std::optional<TrackSpec> track;
};

/// Robot i's functional observer z' = E z + L B_i u + G y, u = K z + W y (order 0: E, L, G, K empty).
struct ObserverGains
{
  int order = 0;
  std::string method;  ///< polewise | kronecker | approximate | given
  bool exact = false;
  Matrix E;  ///< p x p (Hurwitz)
  Matrix L;  ///< p x n
  Matrix G;  ///< p x r
  Matrix K;  ///< 2 x p
  Matrix W;  ///< 2 x r
};

struct RobotVerification
{
  double residual_20 = 0.0;      ///< ||G C - L A + E L||_F
  double residual_21 = 0.0;      ///< ||L B_ri||_F
  double residual_22 = 0.0;      ///< ||F_i - K L - W C||_F
  ComplexVector observer_poles;  ///< eig(E_i)
};

struct Verification
{
  bool exact = false;
  ComplexVector closed_loop_eigenvalues;  ///< plant + all observers, n + sum p_i values
  double spectral_abscissa = 0.0;         ///< max real part of the above
  ComplexVector controller_eigenvalues;   ///< eig(A + B F)
  std::vector<RobotVerification> per_robot;
};

/// What a spec and a design have in common at their top level: enough for the simulator and the launch
/// checks (robots, initial poses, limits, schedule).
struct FormationBasics
{
  std::string name;
  std::vector<std::string> robots;
  Limits limits;
  ScenarioInfo scenario;
  std::string scenario_yaml;  ///< the `scenario` block as YAML text ("" when absent)
};

/// The linear design of one control mode: the model S' = A S + B u, the global feedback F and every robot's
/// observer. A design has the straight-path mode (curvature 0, every shape) and, on a track, one mode per
/// (shape, curvature of an arc) (docs/observer_design.md, "Curved tracks").
struct ControlMode
{
  std::string shape;                     ///< the shape this mode is for; "" for every shape (the straight-path mode)
  double curvature = 0.0;                ///< kappa [1/m] of the path the mode is linearised on
  Matrix A;                              ///< n x n (empty when the model block was not read)
  std::vector<Matrix> B;                 ///< per robot, n x 2, columns (v_bar_i, omega_i)
  std::vector<Matrix> C;                 ///< per robot, r x n, rows (theta_bar_i, h_1..h_k)
  Matrix F;                              ///< 2N x n, rows (v_bar_1, omega_1, v_bar_2, ...) (empty when not read)
  std::vector<ObserverGains> observers;  ///< per robot
  Verification verification;
  /// Per robot: whether its block (B, C, observer, verification) was read. All true for a whole design.
  std::vector<bool> robot_block_loaded;
  bool model_loaded = false;  ///< A, F and the global verification were read
};

/// A verified formation design. Its own ControlMode part is mode 0, the straight-path design that serves every
/// shape; `track_modes` are modes 1.. for the arcs of a track.
struct Design : ControlMode
{
  int format_version = 2;
  std::string name;
  std::vector<std::string> robots;  ///< index i in every matrix
  double nominal_speed = 0.0;       ///< a [m/s], linearisation speed
  double path_heading = 0.0;        ///< b [rad] of the first path segment
  PlatoonFunctions platoon_functions;
  std::vector<Shape> shapes;  ///< in file order
  Limits limits;
  std::vector<std::string> states;       ///< names of S, n of them
  std::vector<ControlMode> track_modes;  ///< modes 1..: one per (shape, arc curvature) of the track
  ScenarioInfo scenario;                 ///< parsed view of the scenario block
  std::string scenario_yaml;             ///< the spec's `scenario` block, as YAML text ("" when absent)

  int modeCount() const { return 1 + static_cast<int>(track_modes.size()); }
  /// Mode 0 is the design itself (straight path), 1.. the track modes; throws std::out_of_range.
  const ControlMode& mode(int index) const;
  /// The mode for a shape on a path of curvature kappa [1/m]: 0 for kappa == 0 (to 1e-9), the matching track mode
  /// otherwise; -1 if the design has none (a curvature the design was not made for).
  int modeIndex(const std::string& shape, double curvature) const;
  int robotCount() const { return static_cast<int>(robots.size()); }
  int functionCount() const { return static_cast<int>(platoon_functions.H.rows()); }  ///< k
  int stateCount() const { return robotCount() + functionCount(); }                   ///< n = N + k
  int measurementCount() const { return 1 + functionCount(); }                        ///< r = 1 + k
  const Matrix& H() const { return platoon_functions.H; }
  /// Index of a robot by name, -1 if absent.
  int robotIndex(const std::string& robot) const;
  /// The shape of that name, nullptr if absent.
  const Shape* findShape(const std::string& name) const;
  bool hasShape(const std::string& name) const { return findShape(name) != nullptr; }
  /// N x 2 offsets of a shape; throws std::out_of_range naming the shape if absent.
  const Matrix& shapeOffsets(const std::string& name) const;
  std::vector<std::string> shapeNames() const;
};

}  // namespace formation_design

#endif  // FORMATION_DESIGN_TYPES_H
