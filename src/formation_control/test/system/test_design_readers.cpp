// Cross-package test of the design file: every spec in scenarios/ is designed by the real design_formation;
// the runtime reads the result (whole, and each robot's block alone) and runs one controller step that
// must reproduce the global law u_i = F_i S; the Python reader of the figure scripts must read exactly what
// the C++ reader reads (compared through formation_design's design_file_dump).
#include "formation_control/design.h"
#include "formation_control/observer_controller.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <dirent.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace formation_control
{
namespace
{
struct CommandResult
{
  int exit_code = -1;
  std::string output;
};

CommandResult run(const std::string& command)
{
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr)
  {
    return result;
  }
  char buffer[4096];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0)
  {
    result.output.append(buffer, n);
  }
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// The formation specs of scenarios/ (the published-observers file there is an input of --check-observers).
std::vector<std::string> scenarioSpecs()
{
  std::vector<std::string> names;
  DIR* dir = opendir(SCENARIO_DIR);
  if (dir == nullptr)
  {
    return names;
  }
  while (const dirent* entry = readdir(dir))
  {
    const std::string file = entry->d_name;
    const std::string suffix = ".yaml";
    if (file.size() > suffix.size() && file.compare(file.size() - suffix.size(), suffix.size(), suffix) == 0 &&
        file.find("_published_observers") == std::string::npos)
    {
      names.push_back(file.substr(0, file.size() - suffix.size()));
    }
  }
  closedir(dir);
  std::sort(names.begin(), names.end());
  return names;
}

/// Exact comparison of two JSON documents (numbers as doubles), naming the first difference.
void expectSameJson(const YAML::Node& a, const YAML::Node& b, const std::string& path)
{
  ASSERT_EQ(a.Type(), b.Type()) << path;
  if (a.IsMap())
  {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (const auto& entry : a)
    {
      const std::string key = entry.first.Scalar();
      ASSERT_TRUE(b[key]) << path << "." << key << " missing in the Python reader's output";
      expectSameJson(entry.second, b[key], path + "." + key);
    }
  }
  else if (a.IsSequence())
  {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (size_t i = 0; i < a.size(); ++i)
    {
      expectSameJson(a[i], b[i], path + "[" + std::to_string(i) + "]");
    }
  }
  else if (a.IsScalar())
  {
    double x = 0.0, y = 0.0;
    if (YAML::convert<double>::decode(a, x) && YAML::convert<double>::decode(b, y))
    {
      EXPECT_EQ(x, y) << path;
    }
    else
    {
      EXPECT_EQ(a.Scalar(), b.Scalar()) << path;
    }
  }
}

class DesignReaders : public ::testing::TestWithParam<std::string>
{
protected:
  void SetUp() override
  {
    char dir[] = "/tmp/test_design_readersXXXXXX";
    ASSERT_NE(mkdtemp(dir), nullptr);
    dir_ = dir;
    design_path_ = dir_ + "/" + GetParam() + ".design.yaml";
    const CommandResult designed =
        run(std::string(DESIGN_FORMATION_BIN) + " " + SCENARIO_DIR + "/" + GetParam() + ".yaml -o " + design_path_);
    ASSERT_EQ(designed.exit_code, 0) << designed.output;
  }
  void TearDown() override { run("rm -rf " + dir_); }

  std::string dir_;
  std::string design_path_;
};

TEST_P(DesignReaders, EveryRobotsBlockRunsOneStepOfTheGlobalLaw)
{
  Design whole;
  std::string error;
  ASSERT_TRUE(loadDesignFile(design_path_, &whole, &error)) << error;
  ASSERT_TRUE(whole.model_loaded);
  const int n = whole.stateCount();
  const int robot_count = whole.robotCount();
  constexpr double DT = 0.05;  // [s], the controllers' default period

  // The centralised law on an arbitrary state.
  Vector s = Vector::LinSpaced(n, -0.3, 0.4);
  CentralizedController centralized(whole);
  for (int i = 0; i < robot_count; ++i)
  {
    centralized.resetApplied(i, {whole.nominal_speed, 0.0});
  }
  const std::vector<ControllerStep> central = centralized.step(s, DT);
  ASSERT_EQ(static_cast<int>(central.size()), robot_count);
  const Vector u_all = whole.F * s;
  for (int i = 0; i < robot_count; ++i)
  {
    EXPECT_NEAR(central[i].demand.linear, whole.nominal_speed + u_all(2 * i), 1e-12);
    EXPECT_NEAR(central[i].demand.angular, u_all(2 * i + 1), 1e-12);
  }

  for (int i = 0; i < robot_count; ++i)
  {
    const std::string& robot = whole.robots[i];
    Design mine;
    ASSERT_TRUE(loadDesignFile(design_path_, &mine, &error, ReadOptions::robotOnly(robot))) << error;
    ASSERT_TRUE(mine.robot_block_loaded[i]);
    EXPECT_FALSE(mine.model_loaded);
    EXPECT_EQ(mine.observers[i].L, whole.observers[i].L);
    EXPECT_EQ(mine.observers[i].W, whole.observers[i].W);

    // A state the robot measures completely (others' headings zero): then z0 = L pinv(C) y = L S exactly
    // and the first command is the global law's u_i = F_i S, up to the design's residual of (22).
    Vector state = s;
    for (int j = 0; j < robot_count; ++j)
    {
      state(j) = j == i ? 0.2 : 0.0;
    }
    const Vector y = mine.C[i] * state;
    ObserverController controller(mine, i);
    controller.resetApplied({mine.nominal_speed, 0.0});
    const ControllerStep step = controller.step(y, DT);
    const Eigen::Vector2d expected = whole.F.middleRows(2 * i, 2) * state;
    const double tolerance =
        1e-9 * (1.0 + expected.norm()) + whole.verification.per_robot[i].residual_22 * state.norm();
    EXPECT_NEAR(step.demand.linear, mine.nominal_speed + expected(0), tolerance) << robot;
    EXPECT_NEAR(step.demand.angular, expected(1), tolerance) << robot;
    EXPECT_TRUE(std::isfinite(step.applied.linear) && std::isfinite(step.applied.angular));
    EXPECT_EQ(controller.observerState().size(), mine.observers[i].order);
  }
}

TEST_P(DesignReaders, PythonReaderReadsWhatTheCppReaderReads)
{
  const auto both = [&](const std::string& extra) {
    const CommandResult cpp = run(std::string(DESIGN_FILE_DUMP_BIN) + " " + design_path_ + extra);
    ASSERT_EQ(cpp.exit_code, 0) << cpp.output;
    const CommandResult python = run("/usr/bin/python3 " + std::string(PYTHON_READER) + " " + design_path_ + extra);
    ASSERT_EQ(python.exit_code, 0) << python.output;
    expectSameJson(YAML::Load(cpp.output), YAML::Load(python.output), GetParam() + extra);
  };
  both("");
  Design whole;
  std::string error;
  ASSERT_TRUE(loadDesignFile(design_path_, &whole, &error)) << error;
  both(" --robot " + whole.robots.back());
}

TEST(DesignReadersSetup, EveryScenarioIsCovered)
{
  EXPECT_GE(scenarioSpecs().size(), 5u);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, DesignReaders, ::testing::ValuesIn(scenarioSpecs()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace formation_control

int main(int argc, char** argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
