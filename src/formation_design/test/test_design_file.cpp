#include <formation_design/design_file.h>

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdio>
#include <fstream>
#include <random>

using namespace formation_design;

namespace
{
/// A consistent three-robot design (k = 5 functions, n = 8 states) with observers of orders 0, 1 and 2.
Design threeRobotDesign()
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-2.0, 2.0);
  const auto random = [&](int rows, int cols) {
    Matrix m(rows, cols);
    for (int i = 0; i < rows; ++i)
    {
      for (int j = 0; j < cols; ++j)
      {
        m(i, j) = uniform(rng);
      }
    }
    return m;
  };
  Design d;
  d.name = "wedge3";
  d.robots = {"robot1", "robot2", "robot3"};
  d.nominal_speed = 0.25;
  d.path_heading = 0.1;
  d.platoon_functions.generated = true;
  d.platoon_functions.tree = "chain";
  d.platoon_functions.beta = 0.12;
  const int N = 3, k = 5, n = 8, r = 6;
  d.platoon_functions.H = Matrix::Zero(k, 3 * N);
  d.platoon_functions.H << 1, -1, 0, 0, 0, 0, 0, 0, 0,  //
      0, 1, -1, 0, 0, 0, 0, 0, 0,                       //
      0, 0, 0, 1, -1, 0, 0.12, -0.12, 0,                //
      0, 0, 0, 0, 1, -1, 0, 0.12, -0.12,                //
      0, 0, 0, 1, 1, 1, 0.12, 0.12, 0.12;
  d.shapes.push_back({"wedge", (Matrix(3, 2) << 0.0, 0.0, -0.7, 0.7, -0.7, -0.7).finished()});
  d.shapes.push_back({"line", (Matrix(3, 2) << 0.0, 0.0, 0.0, 1.0, 0.0, -1.0).finished()});
  d.limits.max_linear_speed = 0.75;
  d.limits.max_angular_speed = 1.5;
  for (int i = 0; i < n; ++i)
  {
    d.states.push_back(i < N ? "theta_bar_" + std::to_string(i + 1) : "h_" + std::to_string(i - N + 1));
  }
  d.A = Matrix::Zero(n, n);
  d.A(5, 2) = 0.25;
  d.A(6, 0) = 0.25 + 1e-17;
  d.F = random(2 * N, n);
  for (int i = 0; i < N; ++i)
  {
    Matrix b = Matrix::Zero(n, 2);
    b(i, 1) = 1.0;
    b(N + (i < 2 ? i : 1), 0) = i < 2 ? 1.0 : -1.0;
    d.B.push_back(b);
    Matrix c = Matrix::Zero(r, n);
    c(0, i) = 1.0;
    c.block(1, N, k, k).setIdentity();
    d.C.push_back(c);
    ObserverGains g;
    g.order = i;
    g.method = i == 0 ? "polewise" : "kronecker";
    g.exact = i != 2;
    g.E = -4.0 * Matrix::Identity(i, i) + (i == 2 ? Matrix::Constant(2, 2, 0.5) : Matrix::Zero(i, i));
    g.L = random(i, n);
    g.G = random(i, r);
    g.K = random(2, i);
    g.W = random(2, r);
    d.observers.push_back(g);
    RobotVerification v;
    v.residual_20 = 1e-16 * (i + 1);
    v.observer_poles = ComplexVector::Constant(i, {-4.0, 0.0});
    d.verification.per_robot.push_back(v);
  }
  d.verification.exact = false;
  d.verification.spectral_abscissa = -0.39;
  d.verification.closed_loop_eigenvalues = ComplexVector(3);
  d.verification.closed_loop_eigenvalues << std::complex<double>(-1.5, 1.5), std::complex<double>(-1.5, -1.5), -4.0;
  d.scenario_yaml =
      "initial_poses: [[-1, 0.8, 0.3], [0.5, -1.2, -0.4], [-2, 0, 0]]\nschedule:\n  - {t: 0, shape: wedge}\n"
      "  - {t: 40, shape: line, heading: 0.5}\nduration: 80\nsettle_time: 20\nworld: room_8x6";
  return d;
}

std::string replaced(std::string text, const std::string& from, const std::string& to)
{
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos)
  {
    text.replace(at, from.size(), to);
  }
  return text;
}

void expectError(const std::string& text, const std::string& fragment, const ReadOptions& options = ReadOptions())
{
  try
  {
    parseDesign(text, options);
    ADD_FAILURE() << "no error; expected one containing '" << fragment << "'";
  }
  catch (const DesignFileError& e)
  {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("docs/design_file.md"), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(DesignFile, RoundTripIsExact)
{
  const Design d = threeRobotDesign();
  const std::string text = writeDesign(d);
  const Design back = parseDesign(text);
  EXPECT_EQ(back.name, d.name);
  EXPECT_EQ(back.robots, d.robots);
  EXPECT_EQ(back.nominal_speed, d.nominal_speed);
  EXPECT_EQ(back.path_heading, d.path_heading);
  EXPECT_EQ(back.H(), d.H());
  ASSERT_EQ(back.shapes.size(), 2u);
  EXPECT_EQ(back.shapeOffsets("line"), d.shapeOffsets("line"));
  EXPECT_EQ(back.shapeNames(), (std::vector<std::string>{"wedge", "line"}));
  EXPECT_EQ(back.limits.max_angular_speed, 1.5);
  EXPECT_EQ(back.limits.max_angular_acceleration, 1.75);
  EXPECT_EQ(back.states, d.states);
  EXPECT_EQ(back.A, d.A);
  EXPECT_EQ(back.F, d.F);
  for (int i = 0; i < 3; ++i)
  {
    EXPECT_EQ(back.B[i], d.B[i]);
    EXPECT_EQ(back.C[i], d.C[i]);
    const auto& o = back.observers[i];
    EXPECT_EQ(o.order, i);
    EXPECT_EQ(o.method, d.observers[i].method);
    EXPECT_EQ(o.exact, d.observers[i].exact);
    EXPECT_EQ(o.E, d.observers[i].E);
    EXPECT_EQ(o.L, d.observers[i].L);
    EXPECT_EQ(o.G, d.observers[i].G);
    EXPECT_EQ(o.K.rows(), 2);
    EXPECT_EQ(o.K, d.observers[i].K);
    EXPECT_EQ(o.W, d.observers[i].W);
    EXPECT_EQ(back.verification.per_robot[i].residual_20, d.verification.per_robot[i].residual_20);
    EXPECT_EQ(back.verification.per_robot[i].observer_poles.size(), i);
    EXPECT_TRUE(back.robot_block_loaded[i]);
  }
  EXPECT_TRUE(back.model_loaded);
  EXPECT_EQ(back.verification.closed_loop_eigenvalues, d.verification.closed_loop_eigenvalues);
  EXPECT_EQ(back.verification.spectral_abscissa, -0.39);
  ASSERT_EQ(back.scenario.initial_poses.size(), 3u);
  EXPECT_EQ(back.scenario.initial_poses[1].y, -1.2);
  ASSERT_EQ(back.scenario.schedule.size(), 2u);
  EXPECT_EQ(*back.scenario.schedule[1].shape, "line");
  EXPECT_EQ(*back.scenario.schedule[1].heading, 0.5);
  EXPECT_EQ(back.scenario.settle_time, 20.0);
  EXPECT_EQ(back.scenario.world, "room_8x6");
  // The block itself is kept verbatim.
  EXPECT_NE(back.scenario_yaml.find("world: room_8x6"), std::string::npos);
  // Writing what was read gives the same text.
  EXPECT_EQ(writeDesign(back), text);
}

TEST(DesignFile, SelectionsAndSparseMatricesAreCompact)
{
  const std::string text = writeDesign(threeRobotDesign());
  EXPECT_NE(text.find("C: {rows: 6, cols: 8, select: [1, 3, 4, 5, 6, 7]}"), std::string::npos) << text;
  EXPECT_NE(text.find("B: {rows: 8, cols: 2, entries: [[1, 1, 1.0], [4, 0, 1.0]]}"), std::string::npos) << text;
  EXPECT_NE(text.find("  A: {rows: 8, cols: 8, entries: [[5, 2, 0.25], [6, 0, 0.25]]}"), std::string::npos) << text;
  EXPECT_NE(text.find("\n  E: []\n"), std::string::npos);        // order 0
  EXPECT_NE(text.find("\n  K: [[], []]\n"), std::string::npos);  // 2 x 0
  EXPECT_NE(text.find("\n---\nrobot: robot2\n"), std::string::npos);
}

TEST(DesignFile, OneRobotsBlockIsReadAlone)
{
  const Design d = threeRobotDesign();
  // Robot 3's block is corrupt, and so is the model: robot 2's controller never parses them.
  std::string text = writeDesign(d);
  text = replaced(text, "---\nrobot: robot3\n", "---\nrobot: robot3\nB: [[unclosed\n");
  text = replaced(text, "---\nmodel:\n", "---\nmodel:\n  A: {rows: 8, cols: 8, entries: [[9, 9, 1.0]]}\n  junk: [\n");
  const Design mine = parseDesign(text, ReadOptions::robotOnly("robot2"));
  EXPECT_TRUE(mine.robot_block_loaded[1]);
  EXPECT_FALSE(mine.robot_block_loaded[0]);
  EXPECT_FALSE(mine.robot_block_loaded[2]);
  EXPECT_FALSE(mine.model_loaded);
  EXPECT_EQ(mine.observers[1].L, d.observers[1].L);
  EXPECT_EQ(mine.B[1], d.B[1]);
  EXPECT_EQ(mine.H(), d.H());
  // The whole read does see them.
  expectError(text, "malformed YAML");
  expectError(text, "not in the design 'wedge3' (robots: robot1, robot2, robot3)", ReadOptions::robotOnly("robot9"));
}

TEST(DesignFile, TheHeaderIsReadAloneButEveryBlockMustBeThere)
{
  const Design d = threeRobotDesign();
  std::string text = writeDesign(d);
  // The broadcaster's read: header only, so a corrupt robot block or model is not parsed.
  const std::string corrupt = replaced(text, "---\nrobot: robot3\n", "---\nrobot: robot3\nB: [[unclosed\n");
  const Design header = parseDesign(corrupt, ReadOptions::headerOnly());
  EXPECT_EQ(header.H(), d.H());
  EXPECT_EQ(header.robots, d.robots);
  EXPECT_EQ(header.shapeNames(), d.shapeNames());
  EXPECT_FALSE(header.model_loaded);
  for (int i = 0; i < 3; ++i)
  {
    EXPECT_FALSE(header.robot_block_loaded[i]);
  }
  // A missing block is still an error.
  const std::size_t block = text.find("---\nrobot: robot3\n");
  ASSERT_NE(block, std::string::npos);
  expectError(text.substr(0, block), "missing: no block for this robot", ReadOptions::headerOnly());
}

/// The three-robot design with one track mode (shape wedge on arcs of curvature 0.5 1/m), its matrices shifted.
Design withTrackMode(const Design& d)
{
  Design with = d;
  ControlMode mode = static_cast<const ControlMode&>(d);
  mode.shape = d.shapes.front().name;
  mode.curvature = 0.5;
  mode.A.array() += 1.0;
  mode.F.array() -= 1.0;
  for (auto& o : mode.observers)
  {
    o.L.array() *= 2.0;
  }
  with.track_modes = {mode};
  return with;
}

TEST(DesignFile, TrackModesRoundTripAndARobotReadsItsBlocksOfEveryMode)
{
  const Design d = withTrackMode(threeRobotDesign());
  const std::string text = writeDesign(d);
  EXPECT_NE(text.find("track_modes:\n  - {shape: " + d.shapes.front().name + ", curvature: 0.5}"), std::string::npos);
  EXPECT_NE(text.find("---\nmode: 1\nmodel:\n"), std::string::npos);
  EXPECT_NE(text.find("---\nmode: 1\nrobot: robot2\n"), std::string::npos);
  const Design back = parseDesign(text);
  ASSERT_EQ(back.modeCount(), 2);
  EXPECT_EQ(back.mode(1).A, d.track_modes[0].A);
  EXPECT_EQ(back.mode(1).F, d.track_modes[0].F);
  EXPECT_EQ(back.mode(1).observers[2].L, d.track_modes[0].observers[2].L);
  EXPECT_EQ(back.mode(0).A, d.A);
  EXPECT_EQ(back.modeIndex(d.shapes.front().name, 0.5), 1);
  EXPECT_EQ(back.modeIndex(d.shapes.front().name, 0.0), 0);
  EXPECT_EQ(back.modeIndex(d.shapes.front().name, 0.7), -1);
  EXPECT_EQ(writeDesign(back), text);
  // One robot: its blocks of both modes, nobody else's (robot 3's mode-1 block is corrupt and never parsed).
  const std::string corrupt = replaced(text, "---\nmode: 1\nrobot: robot3\n", "---\nmode: 1\nrobot: robot3\nB: [[x\n");
  const Design mine = parseDesign(corrupt, ReadOptions::robotOnly("robot2"));
  EXPECT_TRUE(mine.mode(1).robot_block_loaded[1]);
  EXPECT_FALSE(mine.mode(1).robot_block_loaded[2]);
  EXPECT_EQ(mine.mode(1).observers[1].L, d.track_modes[0].observers[1].L);
  expectError(corrupt, "malformed YAML");
}

TEST(DesignFile, TrackModeBlocksAreChecked)
{
  const std::string text = writeDesign(withTrackMode(threeRobotDesign()));
  // A block of a mode the header does not list, a missing block, a twice-given block, a bad mode number.
  expectError(replaced(text, "---\nmode: 1\nrobot: robot1\n", "---\nmode: 2\nrobot: robot1\n"),
              "is for mode 2, but the header lists 2 (mode 0 and 1 track_modes)");
  expectError(replaced(text, "---\nmode: 1\nrobot: robot1\n", "---\nmode: 1\nrobot: robot2\n"),
              "'mode[1].robot': two blocks for robot 'robot2'", ReadOptions::robotOnly("robot3"));
  expectError(replaced(text, "---\nmode: 1\nmodel:\n", "---\nmodel:\n"), "'model': two model blocks");
  expectError(replaced(text, "curvature: 0.5}", "curvature: 0}"), "'track_modes[0].curvature': must not be 0");
  expectError(replaced(text, "---\nmode: 1\nmodel:\n", "---\nmode: one\nmodel:\n"), "mode");
}

TEST(DesignFile, HandWrittenDocumentsInAnyOrderAreRead)
{
  const Design d = threeRobotDesign();
  std::string text = writeDesign(d);
  // A quoted robot name and a comment before the first key: identified by parsing, not by the fast scan.
  text = replaced(text, "---\nrobot: robot1\n", "---\n# first robot\nrobot: \"robot1\"\n");
  const Design back = parseDesign(text);
  EXPECT_EQ(back.observers[0].W, d.observers[0].W);
  const Design alone = parseDesign(text, ReadOptions::robotOnly("robot1"));
  EXPECT_EQ(alone.observers[0].W, d.observers[0].W);
}

TEST(DesignFile, EveryBadContentNamesItsKeyPath)
{
  const std::string good = writeDesign(threeRobotDesign());
  expectError("", "empty");
  expectError(replaced(good, "format_version: 2", "format_version: 1"), "understands format_version 2");
  expectError(replaced(good, "nominal_speed: 0.25", "nominal_speed: -0.25"), "'nominal_speed': must be > 0");
  expectError(replaced(good, "nominal_speed: 0.25", "nominal_speed: fast"), "'nominal_speed': expected a number");
  expectError(replaced(good, "path_heading: 0.1", "path_heading: .nan"), "'path_heading': must be finite");
  expectError(replaced(good, "robots: [robot1, robot2, robot3]", "robots: [robot1, robot2, robot1]"),
              "duplicate name 'robot1'");
  expectError(replaced(good, "max_linear_speed: 0.75, ", ""), "'limits.max_linear_speed': missing");
  expectError(replaced(good, "select: [1, 3, 4, 5, 6, 7]", "select: [1, 3, 4, 5, 6, 8]"),
              "'robot2.C.select[5]': index 8 out of range [0, 8)");
  expectError(replaced(good, "select: [1, 3, 4, 5, 6, 7]", "select: [0, 3, 4, 5, 6, 7]"),
              "'robot2.C': must select (theta_bar_2, h_1..h_5)");
  expectError(replaced(good, "C: {rows: 6, cols: 8, select: [2", "C: {rows: 5, cols: 8, select: [2"),
              "'robot3.C': expected 6 rows, got 5");
  expectError(replaced(good, "---\nrobot: robot3\n", "---\nrobot: robot7\n"), "robot 'robot7', which is not in");
  expectError(replaced(good, "shape: line", "shape: circle"), "'scenario.schedule[1].shape': unknown shape 'circle'");
  expectError(replaced(good, "{t: 40,", "{t: -1,"), "'scenario.schedule[1].t': schedule times must not decrease");
  const size_t robot3 = good.find("---\nrobot: robot3\n");
  expectError(good.substr(0, robot3), "'robot3': missing");
  const size_t model = good.find("---\nmodel:");
  expectError(good.substr(0, model) + good.substr(good.find("---\nrobot: robot1")), "'model': missing");
  EXPECT_NO_THROW(parseDesign(good.substr(0, model) + good.substr(good.find("---\nrobot: robot1")),
                              ReadOptions::robotOnly("robot1")));
}

TEST(DesignFile, UnstableObserverIsRefused)
{
  Design d = threeRobotDesign();
  d.observers[1].E(0, 0) = 0.5;
  expectError(writeDesign(d), "'robot2.observer.E': is not Hurwitz");
}

TEST(DesignFile, WrongSizedDenseMatrix)
{
  Design d = threeRobotDesign();
  d.observers[2].W = Matrix::Ones(2, 5);
  expectError(writeDesign(d), "'robot3.observer.W': expected 6 columns, got 5");
}

TEST(FormationBasics, ReadsASpecWithDefaultsAndADesignAlike)
{
  const std::string spec =
      "name: line2\nrobots: [a, b]\nnominal_speed: 0.25\nlimits: {max_linear_speed: 0.5}\n"
      "scenario:\n  initial_poses: [[0, 0, 0], [1, 2, 0.5]]\n  duration: 60\n  anything_else: 3\n";
  Limits defaults;
  defaults.max_angular_speed = 2.0;
  const FormationBasics basics = parseFormationBasics(spec, defaults);
  EXPECT_EQ(basics.robots, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(basics.limits.max_linear_speed, 0.5);
  EXPECT_EQ(basics.limits.max_angular_speed, 2.0);
  ASSERT_EQ(basics.scenario.initial_poses.size(), 2u);
  EXPECT_EQ(basics.scenario.initial_poses[1].theta, 0.5);
  EXPECT_EQ(basics.scenario.duration, 60.0);
  EXPECT_EQ(basics.scenario.world, "");  // absent: an empty world

  const FormationBasics from_design = parseFormationBasics(writeDesign(threeRobotDesign()));
  EXPECT_EQ(from_design.robots.size(), 3u);
  EXPECT_EQ(from_design.limits.max_linear_speed, 0.75);
  EXPECT_EQ(from_design.scenario.schedule.size(), 2u);

  EXPECT_THROW(parseFormationBasics("robots: [a, b]\nlimits: {max_speed: 1}\n"), DesignFileError);
  EXPECT_THROW(parseFormationBasics("robots: [a, b]\nscenario: {initial_poses: [[0, 0, 0]]}\n"), DesignFileError);
  EXPECT_THROW(parseFormationBasics("name: x\n"), DesignFileError);
}

TEST(FormationBasics, ReadsTheScenarioWorld)
{
  const std::string spec = "robots: [a]\nscenario:\n  initial_poses: [[0, 0, 0]]\n  world: ";
  EXPECT_EQ(parseFormationBasics(spec + "room_8x6_pillar\n").scenario.world, "room_8x6_pillar");
  EXPECT_EQ(parseFormationBasics(spec + "../maps/lab.yaml\n").scenario.world, "../maps/lab.yaml");
  for (const char* bad : {"\"\"\n", "[room_8x6]\n", "{name: room_8x6}\n"})
  {
    try
    {
      parseFormationBasics(spec + bad);
      ADD_FAILURE() << "accepted world: " << bad;
    }
    catch (const DesignFileError& e)
    {
      EXPECT_NE(std::string(e.what()).find("'scenario.world'"), std::string::npos) << e.what();
    }
  }
}

TEST(AtomicFile, WholeOrNothing)
{
  char dir_template[] = "/tmp/formation_design_testXXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::string dir = dir_template;
  const std::string path = dir + "/design.yaml";
  std::string error;
  ASSERT_TRUE(writeFileAtomically(path, "first\n", &error)) << error;
  ASSERT_TRUE(writeFileAtomically(path, "second\n", &error)) << error;
  EXPECT_EQ(readTextFile(path), "second\n");
  EXPECT_FALSE(writeFileAtomically(dir + "/missing/design.yaml", "x", &error));
  EXPECT_NE(error.find("missing/design.yaml"), std::string::npos) << error;
  EXPECT_THROW(readTextFile(dir + "/absent.yaml"), DesignFileError);
  std::remove(path.c_str());
  EXPECT_EQ(rmdir(dir.c_str()), 0) << "a temporary file was left behind";
}
