// The design file (docs/design_file.md): written by design_formation, read by the runtime, the simulator
// and the tests. One reader and one writer, plain C++17 on yaml-cpp.
//
//   std::string text = writeDesign(design);                       // compact, exact numbers
//   Design whole = parseDesign(text);                             // throws DesignFileError
//   Design mine = parseDesign(text, ReadOptions::robotOnly("robot2"));   // header + one robot's block
//   FormationBasics basics = parseFormationBasics(spec_or_design_text);  // robots, limits, scenario
#ifndef FORMATION_DESIGN_DESIGN_FILE_H
#define FORMATION_DESIGN_DESIGN_FILE_H

#include <formation_design/types.h>

#include <optional>
#include <stdexcept>
#include <string>

namespace formation_design
{
/// The format this library writes and reads.
constexpr int DESIGN_FORMAT_VERSION = 2;

/// Malformed or inconsistent content; what() names the key path and the rule, and the doc to read.
class DesignFileError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Which parts of a design to read. The header (names, functions, shapes, limits, scenario) is always read.
struct ReadOptions
{
  bool read_model = true;            ///< A, F and the global verification (the centralised law needs them)
  bool read_robots = true;           ///< false: no robot block is read (they must still be there)
  std::optional<std::string> robot;  ///< read only this robot's block; all robots when empty

  static ReadOptions robotOnly(const std::string& name)
  {
    ReadOptions options;
    options.read_model = false;
    options.robot = name;
    return options;
  }
  /// The header only: what the broadcaster needs (functions, shapes, limits, track modes, scenario).
  static ReadOptions headerOnly()
  {
    ReadOptions options;
    options.read_model = false;
    options.read_robots = false;
    return options;
  }
};

/// The design as text: a header document, a model document and one document per robot.
std::string writeDesign(const Design& design);

/// Parses and checks a design (sizes consistent, values finite, observers Hurwitz, C_i the selector of
/// (theta_bar_i, h)). Throws DesignFileError.
Design parseDesign(const std::string& text, const ReadOptions& options = ReadOptions());

/// Reads a file, then parseDesign; errors name the path.
Design loadDesign(const std::string& path, const ReadOptions& options = ReadOptions());

/// The top-level keys a formation spec and a design share (`name`, `robots`, `limits`, `scenario`), read
/// leniently from either (other keys are ignored; missing limits keep `defaults`). Throws DesignFileError.
FormationBasics parseFormationBasics(const std::string& text, const Limits& defaults = Limits());
FormationBasics loadFormationBasics(const std::string& path, const Limits& defaults = Limits());

/// Reads a whole file into a string; throws DesignFileError naming the path.
std::string readTextFile(const std::string& path);

/// Writes `content` to `path` through a temporary file in the same directory and rename(2), so readers see
/// the old file or the whole new one. On failure nothing is left behind; returns false with `error` set.
bool writeFileAtomically(const std::string& path, const std::string& content, std::string* error);

/// Checks that the robots a launch file started are exactly the design's robots, in order.
bool checkRobotsMatch(const Design& design, const std::vector<std::string>& robots, std::string* error);

}  // namespace formation_design

#endif  // FORMATION_DESIGN_DESIGN_FILE_H
