// The design file (docs/design_file.md): the tool's output and the runtime's input. ROS-free.
//
// Reading:  Design design = loadDesign("wedge3_design.yaml");   // throws DesignFileError with the key path
// Writing:  writeFileAtomically(path, designToYaml(design));      // temp file + rename, or nothing
#ifndef OBSERVER_DESIGN_DESIGN_FILE_H
#define OBSERVER_DESIGN_DESIGN_FILE_H

#include <observer_design/formation_types.h>
#include <observer_design/numerics.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace observer_design
{
/// One robot's observer as the runtime applies it: z' = E z + L B_i u + G y, u = K z + W y.
struct ObserverDesign
{
  int order = 0;
  std::string method;  ///< polewise | kronecker | approximate | given
  bool exact = false;
  Matrix E, L, G, K, W;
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
  double spectral_abscissa = 0.0;
  ComplexVector controller_eigenvalues;  ///< eig(A + B F)
  std::vector<RobotVerification> per_robot;
};

struct Design
{
  int format_version = 1;
  std::string name;
  std::vector<std::string> robots;
  double nominal_speed = 0.0;  ///< a [m/s]
  double path_heading = 0.0;   ///< b [rad]
  PlatoonFunctions platoon_functions;
  std::vector<Shape> shapes;
  Limits limits;
  std::vector<std::string> states;
  Matrix A;
  std::vector<Matrix> B;                  ///< per robot, n x 2
  std::vector<Matrix> C;                  ///< per robot, r x n
  Matrix F;                               ///< 2N x n
  std::vector<ObserverDesign> observers;  ///< per robot
  Verification verification;
  std::string scenario_yaml;  ///< the spec's `scenario` section as YAML text ("" when absent)

  int numRobots() const { return static_cast<int>(robots.size()); }
  /// Index of a robot by name, -1 if unknown.
  int robotIndex(const std::string& robot) const;
};

/// Malformed or inconsistent design content; what() names the key path and the rule.
class DesignFileError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// The design as YAML text (docs/design_file.md), numbers in shortest round-trip form.
std::string designToYaml(const Design& design);

/// Parses and checks a design (all keys of docs/design_file.md, sizes consistent, values finite).
Design parseDesign(const std::string& yaml_text);

/// Reads a design file; throws DesignFileError (also for I/O failures, with the path).
Design loadDesign(const std::string& path);

/// Writes `content` to `path` via a temporary file in the same directory and rename(2), so readers see the
/// old file or the whole new one. On failure nothing is left behind; returns false with `error` set.
bool writeFileAtomically(const std::string& path, const std::string& content, std::string* error);

}  // namespace observer_design

#endif  // OBSERVER_DESIGN_DESIGN_FILE_H
