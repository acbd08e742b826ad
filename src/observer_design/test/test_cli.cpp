// The real design_formation binary: exit codes, messages, stdout discipline, and no output file on failure.
#include <observer_design/design_file.h>

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace
{
struct CliResult
{
  int exit_code = -1;
  std::string out, err;
};

std::string readAll(const std::string& path)
{
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool exists(const std::string& path)
{
  struct stat info;
  return stat(path.c_str(), &info) == 0;
}

class DesignFormationCli : public testing::Test
{
protected:
  void SetUp() override
  {
    char name[] = "/tmp/test_cli_XXXXXX";
    dir_ = mkdtemp(name);
  }
  void TearDown() override
  {
    const std::string command = "rm -rf '" + dir_ + "'";
    EXPECT_EQ(std::system(command.c_str()), 0);
  }

  CliResult run(const std::string& args)
  {
    CliResult r;
    const std::string out = dir_ + "/stdout.txt", err = dir_ + "/stderr.txt";
    const std::string command = std::string(DESIGN_FORMATION_BIN) + " " + args + " >" + out + " 2>" + err;
    const int status = std::system(command.c_str());
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = readAll(out);
    r.err = readAll(err);
    std::remove(out.c_str());
    std::remove(err.c_str());
    return r;
  }

  std::string writeSpec(const std::string& text)
  {
    const std::string path = dir_ + "/spec.yaml";
    std::ofstream(path) << text;
    return path;
  }

  /// A bad spec: the exit code, a message with every fragment, no design file, nothing on stdout.
  void expectRejected(const std::string& spec_text, int exit_code, const std::vector<std::string>& fragments)
  {
    const std::string output = dir_ + "/design.yaml";
    const CliResult r = run(writeSpec(spec_text) + " -o " + output);
    EXPECT_EQ(r.exit_code, exit_code) << r.err;
    for (const auto& fragment : fragments)
    {
      EXPECT_NE(r.err.find(fragment), std::string::npos) << "missing '" << fragment << "' in:\n" << r.err;
    }
    EXPECT_FALSE(exists(output)) << "a design file was written on failure";
    EXPECT_TRUE(r.out.empty()) << r.out;
    const CliResult to_stdout = run(dir_ + "/spec.yaml -o -");
    EXPECT_EQ(to_stdout.exit_code, exit_code);
    EXPECT_TRUE(to_stdout.out.empty()) << "stdout must stay empty on failure:\n" << to_stdout.out;
  }

  std::string dir_;
};

const std::string BASE = R"(name: wedge3
robots: [robot1, robot2, robot3]
nominal_speed: 0.25
path_heading: 0.0
platoon_functions: {tree: star, alpha: 0.0, beta: 0.12}
shapes:
  wedge: [[0.0, 0.0], [-0.8, 0.8], [-0.8, -0.8]]
controller: {method: lqr, q: 1.0, r: [1.0, 20.0]}
observer: {method: auto}
scenario:
  schedule: [{t: 0.0, shape: wedge}]
)";

std::string with(const std::string& from, const std::string& to)
{
  std::string text = BASE;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

std::string scenario(const std::string& name)
{
  return std::string(SCENARIO_DIR) + "/" + name;
}

constexpr int EXIT_USAGE = 1, EXIT_INVALID = 2, EXIT_INFEASIBLE = 3, EXIT_IO = 4;
}  // namespace

TEST_F(DesignFormationCli, HelpDocumentsTheExitCodes)
{
  const CliResult r = run("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* fragment :
       {"Exit codes", "invalid spec", "infeasible", "I/O error", "-o -", "--check-observers", "docs/spec_format.md"})
  {
    EXPECT_NE(r.out.find(fragment), std::string::npos) << fragment;
  }
}

TEST_F(DesignFormationCli, UsageErrors)
{
  EXPECT_EQ(run(writeSpec(BASE)).exit_code, EXIT_USAGE);  // no -o
  EXPECT_EQ(run("--frobnicate").exit_code, EXIT_USAGE);
  EXPECT_EQ(run(dir_ + "/a.yaml " + dir_ + "/b.yaml -o -").exit_code, EXIT_USAGE);
}

TEST_F(DesignFormationCli, WritesTheDesignAndTheReport)
{
  const std::string output = dir_ + "/design.yaml", report = dir_ + "/report.txt";
  const CliResult r = run(scenario("wedge3.yaml") + " -o " + output + " --report " + report);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  const observer_design::Design design = observer_design::loadDesign(output);
  EXPECT_EQ(design.name, "wedge3");
  EXPECT_EQ(design.observers.size(), 3u);
  EXPECT_TRUE(design.verification.exact);
  EXPECT_LT(design.verification.spectral_abscissa, 0.0);
  EXPECT_DOUBLE_EQ(design.limits.max_linear_acceleration, 0.3);  // default filled in
  EXPECT_NE(readAll(report).find("Time per stage"), std::string::npos);
}

TEST_F(DesignFormationCli, DashOWritesOnlyTheDesignToStdout)
{
  const CliResult r = run(scenario("paper_section4.yaml") + " -o -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const observer_design::Design design = observer_design::parseDesign(r.out);  // all of stdout is the design
  EXPECT_EQ(design.name, "paper_section4");
  EXPECT_NE(r.err.find("Status: SUCCESS"), std::string::npos);  // the report went to stderr
}

TEST_F(DesignFormationCli, MalformedYaml)
{
  expectRejected("name: [unclosed\n", EXIT_INVALID, {"invalid spec", "malformed YAML", "line"});
}

TEST_F(DesignFormationCli, MissingKey)
{
  expectRejected(with("nominal_speed: 0.25\n", ""), EXIT_INVALID,
                 {"nominal_speed: missing required key", "(see docs/spec_format.md)"});
}

TEST_F(DesignFormationCli, UnknownKey)
{
  expectRejected(with("path_heading: 0.0", "path_heading: 0.0\ncolour: red"), EXIT_INVALID, {"colour: unknown key"});
}

TEST_F(DesignFormationCli, WrongMatrixSize)
{
  expectRejected(with("{method: lqr, q: 1.0, r: [1.0, 20.0]}", "{method: given, F: [[1, 2, 3]]}"), EXIT_INVALID,
                 {"controller.F", "must have 6 rows, has 1"});
}

TEST_F(DesignFormationCli, NonSpanningTree)
{
  expectRejected(with("tree: star", "tree: [[0, 1], [0, 1]]"), EXIT_INVALID,
                 {"platoon_functions.tree[1]", "spanning tree"});
}

TEST_F(DesignFormationCli, DuplicateRobotNames)
{
  expectRejected(with("[robot1, robot2, robot3]", "[robot1, robot1, robot3]"), EXIT_INVALID,
                 {"robots[1]", "duplicate robot name"});
}

TEST_F(DesignFormationCli, NonPositiveBetaIsInfeasible)
{
  expectRejected(with("beta: 0.12", "beta: -0.12"), EXIT_INFEASIBLE,
                 {"infeasible design", "beta = -0.12 <= 0", "right half plane"});
}

TEST_F(DesignFormationCli, NonPositiveNominalSpeed)
{
  expectRejected(with("nominal_speed: 0.25", "nominal_speed: 0.0"), EXIT_INVALID,
                 {"nominal_speed: 0.0 is invalid: must be > 0"});
}

TEST_F(DesignFormationCli, NanAndInf)
{
  expectRejected(with("alpha: 0.0", "alpha: .nan"), EXIT_INVALID, {"platoon_functions.alpha", "finite"});
  expectRejected(with("[-0.8, 0.8]", "[-0.8, .inf]"), EXIT_INVALID, {"shapes.wedge[1][1]", "finite"});
  expectRejected(with("t: 0.0", "t: -.inf"), EXIT_INVALID, {"scenario.schedule[0].t", "finite"});
}

TEST_F(DesignFormationCli, ShapeWithTheWrongNumberOfRobots)
{
  expectRejected(with("[[0.0, 0.0], [-0.8, 0.8], [-0.8, -0.8]]", "[[0.0, 0.0], [-0.8, 0.8]]"), EXIT_INVALID,
                 {"shapes.wedge", "3 expected, 2 given"});
}

TEST_F(DesignFormationCli, ScheduleNamingAnUnknownShape)
{
  expectRejected(with("shape: wedge}", "shape: column}"), EXIT_INVALID,
                 {"scenario.schedule[0].shape", "column", "names no shape"});
}

TEST_F(DesignFormationCli, UnreadableSpecAndUnwritableOutputAreIoErrors)
{
  CliResult r = run(dir_ + "/no_such_spec.yaml -o " + dir_ + "/design.yaml");
  EXPECT_EQ(r.exit_code, EXIT_IO);
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
  const std::string output = dir_ + "/missing_dir/design.yaml";
  r = run(scenario("line2.yaml") + " -o " + output);
  EXPECT_EQ(r.exit_code, EXIT_IO) << r.err;
  EXPECT_NE(r.err.find("I/O error"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(output));
}

TEST_F(DesignFormationCli, CheckObserversReportsThePublishedMatricesFindings)
{
  const CliResult r = run("--check-observers " + scenario("paper_section4_published_observers.yaml") + " " +
                          scenario("paper_section4.yaml"));
  EXPECT_EQ(r.exit_code, EXIT_INFEASIBLE) << r.err;
  for (const char* fragment :
       {"VIOLATES (20)-(22)", "closed loop as stated: UNSTABLE, spectral abscissa 0.32",
        "consistent for every robot only in the ordering S = (h_1, h_2, theta_i, theta_j), y_i = (h_1, h_2, theta_i)",
        "K_2(2,1) = 0.54255 instead of the printed 0.054255"})
  {
    EXPECT_NE(r.out.find(fragment), std::string::npos) << "missing '" << fragment << "' in:\n" << r.out;
  }
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
