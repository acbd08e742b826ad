// Runtime view of a formation design file (docs/design_file.md, written by observer_design's
// design_formation): the model, the global feedback F and every robot's functional observer.
// ROS-free: the ROS shell passes the YAML text in (it arrives as a string parameter).
#ifndef FORMATION_CONTROL_DESIGN_H
#define FORMATION_CONTROL_DESIGN_H

#include <Eigen/Dense>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace formation_control
{
using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

/// Velocity and acceleration limits of every robot (SI units).
struct Limits
{
  double max_linear_speed = 1.0;           ///< [m/s]
  double max_angular_speed = 5.236;        ///< [rad/s]
  double max_linear_acceleration = 0.3;    ///< [m/s^2]
  double max_angular_acceleration = 1.75;  ///< [rad/s^2]
};

/// Robot i's functional observer z' = E z + L B_i u + G y, u = K z + W y (order 0: E, L, G, K empty).
struct ObserverGains
{
  int order = 0;
  Matrix E;  ///< p x p
  Matrix L;  ///< p x n
  Matrix G;  ///< p x r
  Matrix K;  ///< 2 x p
  Matrix W;  ///< 2 x r
};

/// One `scenario.schedule` entry: at time t [s] switch to `shape` and/or to path heading `heading` [rad].
struct ScheduleEntry
{
  double time = 0.0;
  std::optional<std::string> shape;
  std::optional<double> heading;
};

struct Pose2D
{
  double x = 0.0;      ///< [m] in map
  double y = 0.0;      ///< [m] in map
  double theta = 0.0;  ///< [rad] in map
};

/// The part of the spec's `scenario` block the runtime and the tests use (absent keys stay empty/zero).
struct ScenarioInfo
{
  std::vector<Pose2D> initial_poses;
  std::vector<ScheduleEntry> schedule;
  double duration = 0.0;     ///< [s]
  double settle_time = 0.0;  ///< [s]
};

struct Design
{
  std::string name;
  std::vector<std::string> robots;       ///< index i in every matrix
  double nominal_speed = 0.0;            ///< a [m/s]
  double path_heading = 0.0;             ///< b of the first path segment [rad]
  Matrix H;                              ///< k x 3N over [xi - p; eta - q; theta_bar]
  std::vector<std::string> shape_names;  ///< in file order
  std::map<std::string, Matrix> shapes;  ///< name -> N x 2 offsets (p along, q across) [m]
  Limits limits;
  Matrix A;               ///< n x n
  std::vector<Matrix> B;  ///< per robot, n x 2, columns (v_bar_i, omega_i)
  std::vector<Matrix> C;  ///< per robot, r x n, rows (theta_bar_i, h_1..h_k)
  Matrix F;               ///< 2N x n
  std::vector<ObserverGains> observers;
  ScenarioInfo scenario;

  int robotCount() const { return static_cast<int>(robots.size()); }
  int functionCount() const { return static_cast<int>(H.rows()); }   ///< k
  int stateCount() const { return robotCount() + functionCount(); }  ///< n = N + k
  int measurementCount() const { return 1 + functionCount(); }       ///< r = 1 + k
  int robotIndex(const std::string& robot) const;                    ///< -1 if absent
};

/// Parses and validates a design file's text. On failure returns false and says what and where
/// (key path, expected and actual size); `design` is then unspecified.
bool parseDesign(const std::string& yaml_text, Design* design, std::string* error);

/// Reads a design file from disk, then parseDesign.
bool loadDesignFile(const std::string& path, Design* design, std::string* error);

/// Checks that the robots a launch file started are exactly the design's robots, in order.
bool checkRobotsMatch(const Design& design, const std::vector<std::string>& robots, std::string* error);

}  // namespace formation_control

#endif  // FORMATION_CONTROL_DESIGN_H
