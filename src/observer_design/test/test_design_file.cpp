// The design file: round trip through YAML, strict reading, atomic writing.
#include <observer_design/design_file.h>

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>
#include <cstdio>
#include <fstream>

using observer_design::ComplexVector;
using observer_design::Design;
using observer_design::Matrix;

namespace
{
Design smallDesign()
{
  Design d;
  d.name = "pair";
  d.robots = {"robot1", "robot2"};
  d.nominal_speed = 2.0;
  d.path_heading = 0.1;
  d.platoon_functions.generated = false;
  d.platoon_functions.H = Matrix(2, 6);
  d.platoon_functions.H << 1, -1, 0, 0, 0.2, -0.2, 0, 0, 1, 1, 0.5, 0.5;
  d.shapes = {{"paper", {{0.0, 0.0}, {0.0, 1.0 / 3.0}}}};
  d.limits.max_linear_speed = 0.75;
  d.states = {"theta_bar_1", "theta_bar_2", "h_1", "h_2"};
  d.A = Matrix::Zero(4, 4);
  d.A(3, 0) = d.A(3, 1) = 2.0;
  d.B = {Matrix::Random(4, 2), Matrix::Random(4, 2)};
  d.C = {Matrix::Random(3, 4), Matrix::Random(3, 4)};
  d.F = Matrix::Random(4, 4);
  observer_design::ObserverDesign first;
  first.order = 1;
  first.method = "polewise";
  first.exact = true;
  first.E = Matrix::Constant(1, 1, -4.0);
  first.L = Matrix::Random(1, 4);
  first.G = Matrix::Random(1, 3);
  first.K = Matrix::Random(2, 1);
  first.W = Matrix::Random(2, 3);
  observer_design::ObserverDesign none;  // order 0: empty E, L, G; K is 2 x 0
  none.method = "polewise";
  none.exact = true;
  none.K = Matrix(2, 0);
  none.W = Matrix::Random(2, 3);
  none.E = Matrix(0, 0);
  none.L = Matrix(0, 4);
  none.G = Matrix(0, 3);
  d.observers = {first, none};
  d.verification.exact = true;
  d.verification.closed_loop_eigenvalues = ComplexVector(3);
  d.verification.closed_loop_eigenvalues << std::complex<double>(-1.5, -1.5), std::complex<double>(-1.5, 1.5), -4.0;
  d.verification.spectral_abscissa = -1.5;
  d.verification.controller_eigenvalues = d.verification.closed_loop_eigenvalues.head(2);
  d.verification.per_robot.resize(2);
  d.verification.per_robot[0].residual_20 = 1e-15;
  d.verification.per_robot[0].observer_poles = ComplexVector::Constant(1, -4.0);
  d.scenario_yaml = "initial_poses: [[0, 0, 0], [1, 1, 1]]\nschedule: [{t: 0, shape: paper}]";
  return d;
}

std::string tempDir()
{
  char name[] = "/tmp/test_design_file_XXXXXX";
  return std::string(mkdtemp(name));
}
}  // namespace

TEST(DesignFile, RoundTripPreservesEveryValueExactly)
{
  const Design d = smallDesign();
  const std::string text = observer_design::designToYaml(d);
  const Design back = observer_design::parseDesign(text);
  EXPECT_EQ(back.name, d.name);
  EXPECT_EQ(back.robots, d.robots);
  EXPECT_EQ(back.path_heading, d.path_heading);
  EXPECT_FALSE(back.platoon_functions.generated);
  EXPECT_EQ(back.platoon_functions.H, d.platoon_functions.H);
  ASSERT_EQ(back.shapes.size(), 1u);
  EXPECT_EQ(back.shapes[0].offsets[1][1], 1.0 / 3.0);  // shortest round-trip printing is exact
  EXPECT_EQ(back.limits.max_linear_speed, 0.75);
  EXPECT_EQ(back.limits.max_angular_speed, 5.236);
  EXPECT_EQ(back.A, d.A);
  EXPECT_EQ(back.B[1], d.B[1]);
  EXPECT_EQ(back.C[0], d.C[0]);
  EXPECT_EQ(back.F, d.F);
  EXPECT_EQ(back.observers[0].L, d.observers[0].L);
  EXPECT_EQ(back.observers[0].E(0, 0), -4.0);
  EXPECT_EQ(back.observers[1].order, 0);
  EXPECT_EQ(back.observers[1].K.rows(), 2);
  EXPECT_EQ(back.observers[1].K.cols(), 0);
  EXPECT_EQ(back.observers[1].W, d.observers[1].W);
  EXPECT_TRUE(back.verification.exact);
  EXPECT_EQ(back.verification.closed_loop_eigenvalues, d.verification.closed_loop_eigenvalues);
  EXPECT_EQ(back.verification.per_robot[0].residual_20, 1e-15);
  EXPECT_NE(back.scenario_yaml.find("initial_poses"), std::string::npos);
  // The text follows docs/design_file.md: an order-0 K is written as two empty rows.
  EXPECT_NE(text.find("K:\n      - []\n      - []"), std::string::npos) << text;
}

TEST(DesignFile, MalformedContentNamesTheKey)
{
  std::string text = observer_design::designToYaml(smallDesign());
  const size_t at = text.find("format_version: 1");
  ASSERT_NE(at, std::string::npos);
  try
  {
    std::string broken = text;
    broken.replace(broken.find("nominal_speed: 2"), 16, "nominal_speed: -2");
    observer_design::parseDesign(broken);
    FAIL() << "negative nominal speed accepted";
  }
  catch (const observer_design::DesignFileError& e)
  {
    EXPECT_NE(std::string(e.what()).find("nominal_speed"), std::string::npos) << e.what();
  }
  try
  {
    std::string broken = text;
    broken.replace(broken.find("\nF:"), 3, "\nFF:");
    observer_design::parseDesign(broken);
    FAIL() << "missing F accepted";
  }
  catch (const observer_design::DesignFileError& e)
  {
    EXPECT_NE(std::string(e.what()).find("F: missing required key"), std::string::npos) << e.what();
  }
  EXPECT_THROW(observer_design::parseDesign("a: [1, 2"), observer_design::DesignFileError);
  EXPECT_THROW(observer_design::loadDesign("/nonexistent_dir/x.yaml"), observer_design::DesignFileError);
}

TEST(DesignFile, AtomicWriteReplacesWholeFileAndLeavesNoTemporary)
{
  const std::string dir = tempDir();
  const std::string path = dir + "/design.yaml";
  std::string error;
  ASSERT_TRUE(observer_design::writeFileAtomically(path, observer_design::designToYaml(smallDesign()), &error))
      << error;
  const Design back = observer_design::loadDesign(path);
  EXPECT_EQ(back.name, "pair");
  struct stat info;
  ASSERT_EQ(stat(path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0644u);
  // Writing into a missing directory fails cleanly and creates nothing.
  EXPECT_FALSE(observer_design::writeFileAtomically(dir + "/missing/design.yaml", "x", &error));
  EXPECT_NE(error.find("temporary"), std::string::npos) << error;
  std::remove(path.c_str());
  EXPECT_EQ(rmdir(dir.c_str()), 0) << "a temporary file was left behind in " << dir;
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
