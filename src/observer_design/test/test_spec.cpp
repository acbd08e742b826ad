// Strict spec parsing: the scenario specs parse, and every bad input gets a message naming path, value, rule.
#include <observer_design/spec.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

using observer_design::parseSpecFile;
using observer_design::parseSpecText;
using observer_design::SpecParseResult;
using observer_design::SpecStatus;

namespace
{
const char* const VALID_SPEC = R"(
name: wedge3
robots: [robot1, robot2, robot3]
nominal_speed: 0.25
path_heading: 0.0
platoon_functions: {tree: star, alpha: 0.0, beta: 0.12}
shapes:
  wedge: [[0.0, 0.0], [-0.8, 0.8], [-0.8, -0.8]]
controller: {method: lqr, q: 1.0, r: [1.0, 20.0]}
observer: {method: auto}
limits: {max_linear_speed: 0.75, max_angular_speed: 1.5}
scenario:
  initial_poses: [[0.0, 0.5, 0.0], [-1.5, 1.8, -0.5], [-0.5, -1.5, 0.6]]
  schedule: [{t: 0.0, shape: wedge}]
  anything_goes_here: {free: form}
)";

std::string replaced(const std::string& from, const std::string& to)
{
  std::string text = VALID_SPEC;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the base spec";
  if (at != std::string::npos)
  {
    text.replace(at, from.size(), to);
  }
  return text;
}

/// Every parse error points to the format's documentation.
void expectEveryErrorNamesTheSpecFormatDocument(const SpecParseResult& result)
{
  for (const auto& line : result.errors)
  {
    EXPECT_NE(line.find("(see docs/spec_format.md)"), std::string::npos) << line;
  }
}

/// Expects the spec to be rejected with one message containing every fragment.
void expectRejected(const std::string& text, const std::vector<std::string>& fragments)
{
  const SpecParseResult result = parseSpecText(text);
  ASSERT_EQ(result.status, SpecStatus::INVALID) << text;
  expectEveryErrorNamesTheSpecFormatDocument(result);
  const std::string errors = result.errorText();
  bool found = false;
  for (const auto& line : result.errors)
  {
    bool all = true;
    for (const auto& fragment : fragments)
    {
      all = all && line.find(fragment) != std::string::npos;
    }
    found = found || all;
  }
  std::string wanted;
  for (const auto& fragment : fragments)
  {
    wanted += "'" + fragment + "' ";
  }
  EXPECT_TRUE(found) << "no message contains " << wanted << "; got:\n" << errors;
}

std::string scenario(const std::string& name)
{
  return std::string(SCENARIO_DIR) + "/" + name;
}
}  // namespace

TEST(SpecParsing, ValidSpecParsesWithDefaultsFilledIn)
{
  const SpecParseResult result = parseSpecText(VALID_SPEC);
  ASSERT_TRUE(result.ok()) << result.errorText();
  const auto& spec = result.spec;
  EXPECT_EQ(spec.name, "wedge3");
  EXPECT_EQ(spec.numRobots(), 3);
  EXPECT_EQ(spec.numFunctions(), 5);
  EXPECT_EQ(spec.stateDimension(), 8);
  EXPECT_TRUE(spec.platoon_functions.generated);
  EXPECT_EQ(spec.platoon_functions.tree, "star");
  ASSERT_EQ(spec.platoon_functions.edges.size(), 2u);
  EXPECT_EQ(spec.platoon_functions.edges[1][0], 0);
  EXPECT_EQ(spec.platoon_functions.edges[1][1], 2);
  EXPECT_DOUBLE_EQ(spec.limits.max_linear_speed, 0.75);
  EXPECT_DOUBLE_EQ(spec.limits.max_linear_acceleration, 0.3);    // default
  EXPECT_DOUBLE_EQ(spec.limits.max_angular_acceleration, 1.75);  // default
  ASSERT_EQ(spec.controller.r.size(), 3u);
  EXPECT_DOUBLE_EQ(spec.controller.r[2][1], 20.0);
  EXPECT_EQ(spec.controller.q_diagonal.size(), 8);
  EXPECT_NE(spec.scenario_yaml.find("anything_goes_here"), std::string::npos);
}

TEST(SpecParsing, EveryCommittedScenarioParses)
{
  for (const char* name : {"line2.yaml", "paper_section4.yaml", "switch3.yaml", "turn5.yaml", "wedge3.yaml"})
  {
    const SpecParseResult result = parseSpecFile(scenario(name));
    EXPECT_TRUE(result.ok()) << name << ":\n" << result.errorText();
  }
  const auto paper = parseSpecFile(scenario("paper_section4.yaml"));
  EXPECT_FALSE(paper.spec.platoon_functions.generated);
  EXPECT_EQ(paper.spec.controller.F.rows(), 4);
  EXPECT_EQ(paper.spec.controller.expected_poles.size(), 4u);
}

TEST(SpecParsing, MalformedYamlNamesLineAndColumn)
{
  expectRejected("name: x\nrobots: [a, b\n", {"malformed YAML", "line"});
}

TEST(SpecParsing, MissingRequiredKeyIsNamed)
{
  expectRejected(replaced("nominal_speed: 0.25\n", ""), {"nominal_speed", "missing required key"});
  expectRejected(replaced("controller: {method: lqr, q: 1.0, r: [1.0, 20.0]}\n", ""), {"controller", "missing"});
}

TEST(SpecParsing, UnknownKeysAreErrorsExceptUnderScenario)
{
  expectRejected(replaced("path_heading: 0.0", "path_heading: 0.0\nspeed_limit: 3"), {"speed_limit", "unknown key"});
  expectRejected(replaced("{method: lqr,", "{method: lqr, gain: 2,"), {"controller.gain", "unknown key"});
  expectRejected(replaced("alpha: 0.0,", "alpha: 0.0, gamma: 1,"), {"platoon_functions.gamma", "unknown key"});
  EXPECT_TRUE(parseSpecText(VALID_SPEC).ok());  // scenario.anything_goes_here is accepted
}

TEST(SpecParsing, WrongMatrixSizesAreRejectedWithTheExpectedSize)
{
  expectRejected(replaced("{method: lqr, q: 1.0, r: [1.0, 20.0]}", "{method: given, F: [[1, 2], [3, 4]]}"),
                 {"controller.F", "must have 6 rows, has 2"});
  expectRejected(replaced("{tree: star, alpha: 0.0, beta: 0.12}", "{H: [[1, -1, 0, 0]]}"),
                 {"platoon_functions.H", "must have 9 columns, has 4"});
  expectRejected(replaced("q: 1.0", "q: [1, 2, 3]"), {"controller.q", "n = 8"});
}

TEST(SpecParsing, NonSpanningOrMalformedTreesAreRejected)
{
  expectRejected(replaced("tree: star", "tree: [[0, 1], [1, 0]]"), {"platoon_functions.tree[1]", "cycle"});
  expectRejected(replaced("tree: star", "tree: [[0, 1]]"), {"platoon_functions.tree", "exactly 2 edges"});
  expectRejected(replaced("tree: star", "tree: [[0, 1], [1, 3]]"), {"tree[1][1]", "out of range 0..2"});
  expectRejected(replaced("tree: star", "tree: [[0, 1], [2, 2]]"), {"tree[1]", "two different robots"});
  expectRejected(replaced("tree: star", "tree: ring"), {"platoon_functions.tree", "ring", "chain, star"});
  EXPECT_TRUE(parseSpecText(replaced("tree: star", "tree: [[robot1, robot3], [2, 1]]")).ok());
}

TEST(SpecParsing, DuplicateRobotNamesAreRejected)
{
  expectRejected(replaced("[robot1, robot2, robot3]", "[robot1, robot2, robot1]"),
                 {"robots[2]", "robot1", "duplicate robot name", "robots[0]"});
  expectRejected(replaced("[robot1, robot2, robot3]", "[robot1, robot2, 3robot]"), {"robots[2]", "ROS name"});
}

TEST(SpecParsing, NominalSpeedMustBePositive)
{
  expectRejected(replaced("nominal_speed: 0.25", "nominal_speed: -0.25"),
                 {"nominal_speed: -0.25 is invalid", "must be > 0"});
  expectRejected(replaced("nominal_speed: 0.25", "nominal_speed: 0"), {"nominal_speed", "must be > 0"});
}

TEST(SpecParsing, NonPositiveBetaParsesBecauseItIsAnInfeasibilityNotASyntaxError)
{
  const auto result = parseSpecText(replaced("beta: 0.12", "beta: -0.12"));
  ASSERT_TRUE(result.ok()) << result.errorText();
  EXPECT_DOUBLE_EQ(result.spec.platoon_functions.beta, -0.12);
}

TEST(SpecParsing, NanAndInfAreRejectedAnywhere)
{
  expectRejected(replaced("nominal_speed: 0.25", "nominal_speed: .nan"), {"nominal_speed", "finite"});
  expectRejected(replaced("beta: 0.12", "beta: .inf"), {"platoon_functions.beta", "finite"});
  expectRejected(replaced("[-0.8, 0.8]", "[-0.8, -.Inf]"), {"shapes.wedge[1][1]", "finite"});
  expectRejected(replaced("q: 1.0", "q: .NaN"), {"controller.q", "finite"});
  expectRejected(replaced("{t: 0.0, shape: wedge}", "{t: .nan, shape: wedge}"), {"scenario.schedule[0].t", "finite"});
  expectRejected(replaced("max_angular_speed: 1.5", "max_angular_speed: .inf"), {"limits.max_angular_speed", "finite"});
}

TEST(SpecParsing, ShapeWithWrongNumberOfRobotsIsRejected)
{
  expectRejected(replaced("[[0.0, 0.0], [-0.8, 0.8], [-0.8, -0.8]]", "[[0.0, 0.0], [-0.8, 0.8]]"),
                 {"shapes.wedge", "one offset [p, q] per robot: 3 expected, 2 given"});
}

TEST(SpecParsing, ScheduleNamingAnUnknownShapeIsRejected)
{
  expectRejected(replaced("{t: 0.0, shape: wedge}", "{t: 0.0, shape: line}"),
                 {"scenario.schedule[0].shape", "line", "names no shape", "wedge"});
}

TEST(SpecParsing, ControllerKeysMustMatchTheMethod)
{
  expectRejected(replaced("{method: lqr, q: 1.0, r: [1.0, 20.0]}", "{method: poles, q: 1.0, poles: [-1]}"),
                 {"controller.q", "only used with method: lqr"});
  expectRejected(replaced("{method: lqr, q: 1.0, r: [1.0, 20.0]}", "{method: pid}"),
                 {"controller.method", "pid", "lqr, poles or given"});
  expectRejected(replaced("r: [1.0, 20.0]", "r: [1.0, 0.0]"), {"controller.r[1]", "must be > 0"});
  expectRejected(replaced("{method: lqr, q: 1.0, r: [1.0, 20.0]}",
                          "{method: poles, poles: [-1, -2, -3, -4, -5, -6, [-1, 1], [-1, 2]]}"),
                 {"controller.poles[6]", "conjugate pairs"});
  expectRejected(
      replaced("{method: lqr, q: 1.0, r: [1.0, 20.0]}", "{method: poles, poles: [-1, -2, -3, -4, -5, -6, -7, 8]}"),
      {"controller.poles[7]", "negative real part"});
}

TEST(SpecParsing, PerRobotWeightsAreAccepted)
{
  const auto result = parseSpecText(replaced("r: [1.0, 20.0]", "r: [[1, 2], [3, 4], [5, 6]]"));
  ASSERT_TRUE(result.ok()) << result.errorText();
  EXPECT_DOUBLE_EQ(result.spec.controller.r[2][0], 5.0);
}

TEST(SpecParsing, GivenObserversResolveRelativeToTheSpec)
{
  const auto result = parseSpecFile(scenario("paper_section4.yaml"));
  ASSERT_TRUE(result.ok());
  // The published-observer file has the right shape for the paper's spec.
  std::vector<observer_design::GivenObserver> given;
  std::vector<std::string> errors;
  bool io_error = false;
  ASSERT_TRUE(observer_design::parseGivenObserversFile(scenario("paper_section4_published_observers.yaml"), result.spec,
                                                       "file", &given, &errors, &io_error))
      << errors.front();
  ASSERT_EQ(given.size(), 2u);
  EXPECT_EQ(given[1].L.rows(), 2);
  EXPECT_DOUBLE_EQ(given[1].K(1, 0), 0.054255);
  EXPECT_FALSE(given[0].has_E);

  // A missing file referenced by the spec is an I/O error, not an invalid spec.
  const std::string text = std::string(R"(
name: p
robots: [robot1, robot2]
nominal_speed: 2.0
platoon_functions: {H: [[1.0, -1.0, 0.0, 0.0, 0.2, -0.2], [0.0, 0.0, 1.0, 1.0, 0.5, 0.5]]}
shapes: {paper: [[0, 0], [0, 0]]}
controller: {method: lqr}
observer: {method: given, file: does_not_exist.yaml}
)");
  const auto missing = parseSpecText(text, "/nonexistent_dir");
  EXPECT_EQ(missing.status, SpecStatus::IO_ERROR) << missing.errorText();
  EXPECT_NE(missing.errorText().find("does_not_exist.yaml"), std::string::npos);
  EXPECT_NE(missing.errorText().find("observer.file"), std::string::npos);
  expectEveryErrorNamesTheSpecFormatDocument(missing);
}

TEST(SpecParsing, UnreadableSpecIsAnIoError)
{
  const auto result = parseSpecFile("/nonexistent_dir/spec.yaml");
  EXPECT_EQ(result.status, SpecStatus::IO_ERROR);
  EXPECT_NE(result.errorText().find("cannot open"), std::string::npos);
  expectEveryErrorNamesTheSpecFormatDocument(result);
}

TEST(SpecParsing, ErrorsInAGivenObserversFileNameTheirKeyPathAndTheSpecFormatDocument)
{
  const auto spec = parseSpecFile(scenario("paper_section4.yaml"));
  ASSERT_TRUE(spec.ok());
  const std::string path = testing::TempDir() + "/bad_observers.yaml";
  std::ofstream(path) << "robot1: {L: [[1.0]], G: [[1.0]], K: [[1.0]], W: [[1.0]]}\nrobot3: {}\n";
  std::vector<observer_design::GivenObserver> given;
  std::vector<std::string> errors;
  bool io_error = false;
  EXPECT_FALSE(observer_design::parseGivenObserversFile(path, spec.spec, "observers", &given, &errors, &io_error));
  ASSERT_FALSE(errors.empty());
  EXPECT_NE(errors.front().find("observers.robot3: unknown key"), std::string::npos) << errors.front();
  for (const auto& e : errors)
  {
    EXPECT_NE(e.find("(see docs/spec_format.md)"), std::string::npos) << e;
  }
  std::remove(path.c_str());
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
