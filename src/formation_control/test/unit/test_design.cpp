// Design file reading and platoon-function evaluation (formation_control_core, no ROS).
#include "formation_control/design.h"
#include "formation_control/platoon_functions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace formation_control
{
namespace
{
std::string fixtureText()
{
  std::ifstream file(std::string(FIXTURE_DIR) + "/paper_section4_p1.yaml");
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to)
{
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(Design, ParsesTheHandWrittenPaperDesign)
{
  Design design;
  std::string error;
  ASSERT_TRUE(parseDesign(fixtureText(), &design, &error)) << error;
  EXPECT_EQ(design.robotCount(), 2);
  EXPECT_EQ(design.functionCount(), 2);
  EXPECT_EQ(design.stateCount(), 4);
  EXPECT_DOUBLE_EQ(design.nominal_speed, 2.0);
  EXPECT_EQ(design.observers[1].order, 1);
  EXPECT_DOUBLE_EQ(design.observers[1].K(1, 0), 2.1702);
  EXPECT_DOUBLE_EQ(design.F(3, 3), -1.3638);
  ASSERT_EQ(design.shapeNames(), (std::vector<std::string>{"paper", "shifted"}));
  ASSERT_EQ(design.scenario.schedule.size(), 3u);
  EXPECT_EQ(*design.scenario.schedule[1].shape, "shifted");
  EXPECT_DOUBLE_EQ(*design.scenario.schedule[2].heading, 0.5);
  EXPECT_DOUBLE_EQ(design.scenario.settle_time, 19.0);
  EXPECT_DOUBLE_EQ(design.scenario.initial_poses[1].y, 9.0);
}

TEST(Design, RejectsBadFilesWithTheKeyPath)
{
  Design design;
  std::string error;
  EXPECT_FALSE(
      parseDesign(replaced(fixtureText(), "L: [[0.0, -0.5, 0.0, 1.0]]", "L: [[0.0, -0.5, 1.0]]"), &design, &error));
  EXPECT_NE(error.find("robot1.observer.L': expected 4 columns, got 3"), std::string::npos) << error;
  EXPECT_FALSE(parseDesign(replaced(fixtureText(), "nominal_speed: 2.0", "nominal_speed: -2.0"), &design, &error));
  EXPECT_NE(error.find("nominal_speed"), std::string::npos) << error;
  EXPECT_FALSE(parseDesign(replaced(fixtureText(), "E: [[-4.0]]", "E: [[4.0]]"), &design, &error));
  EXPECT_NE(error.find("Hurwitz"), std::string::npos) << error;
  EXPECT_FALSE(parseDesign(replaced(fixtureText(), "C: [[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]",
                                    "C: [[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"),
                           &design, &error));
  EXPECT_NE(error.find("robot1.C"), std::string::npos) << error;
  EXPECT_FALSE(parseDesign(replaced(fixtureText(), "shape: shifted", "shape: nowhere"), &design, &error));
  EXPECT_NE(error.find("scenario.schedule[1].shape"), std::string::npos) << error;
  EXPECT_FALSE(parseDesign(replaced(fixtureText(), "max_angular_speed: 100.0,", ""), &design, &error));
  EXPECT_NE(error.find("limits.max_angular_speed"), std::string::npos) << error;
  EXPECT_FALSE(parseDesign("[1, 2", &design, &error));
  EXPECT_NE(error.find("YAML"), std::string::npos) << error;
}

TEST(Design, AcceptsOrderZeroObserversBothWays)
{
  const std::string order0 = "  order: 0\n  method: given\n  exact: true\n  E: []\n  L: []\n  G: []\n  K: [[], []]\n";
  std::string text = replaced(fixtureText(),
                              "  order: 1\n  method: given\n  exact: true\n  E: [[-4.0]]\n"
                              "  L: [[0.0, -0.5, 0.0, 1.0]]\n  G: [[2.0, 0.0, 4.0]]\n  K: [[0.2822], [0.2536]]\n",
                              order0);
  Design design;
  std::string error;
  ASSERT_TRUE(parseDesign(text, &design, &error)) << error;
  EXPECT_EQ(design.observers[0].order, 0);
  EXPECT_EQ(design.observers[0].K.rows(), 2);
  EXPECT_EQ(design.observers[0].K.cols(), 0);
  ASSERT_TRUE(parseDesign(replaced(text, "K: [[], []]", "K: []"), &design, &error)) << error;
}

TEST(Design, RobotsMustMatchTheLaunch)
{
  Design design;
  std::string error;
  ASSERT_TRUE(parseDesign(fixtureText(), &design, &error));
  EXPECT_TRUE(checkRobotsMatch(design, {"robot1", "robot2"}, &error));
  EXPECT_FALSE(checkRobotsMatch(design, {"robot1", "robot2", "robot3"}, &error));
  EXPECT_NE(error.find("[robot1, robot2, robot3]"), std::string::npos) << error;
  EXPECT_FALSE(checkRobotsMatch(design, {"robot2", "robot1"}, &error));
}

TEST(Angles, WrapToHalfOpenInterval)
{
  EXPECT_DOUBLE_EQ(wrapAngle(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(wrapAngle(-M_PI), M_PI);
  EXPECT_NEAR(wrapAngle(3.0 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(2.0 * M_PI + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrapAngle(-2.0 * M_PI - 0.1), -0.1, 1e-12);
  EXPECT_NEAR(wrapAngle(1000.5), std::atan2(std::sin(1000.5), std::cos(1000.5)), 1e-9);
  for (double a = -20.0; a < 20.0; a += 0.37)
  {
    const double w = wrapAngle(a);
    EXPECT_GT(w, -M_PI);
    EXPECT_LE(w, M_PI);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12);
  }
}

TEST(PlatoonFunctions, ExplicitHIsThePapersWorldFrameFunctions)
{
  Design design;
  std::string error;
  ASSERT_TRUE(parseDesign(fixtureText(), &design, &error));
  const std::vector<Pose2D> poses = {{-6.0, 1.0, 1.0}, {15.0, 9.0, 2.0 + 2.0 * M_PI}};
  const PlatoonEvaluation eval = evaluatePlatoon(design.H(), design.shapeOffsets("paper"), PathSegment(), poses);
  EXPECT_NEAR(eval.h(0), -6.0 - 15.0 + 0.2 * (1.0 - 2.0), 1e-12);
  EXPECT_NEAR(eval.h(1), 1.0 + 9.0 + 0.5 * (1.0 + 2.0), 1e-12);
  EXPECT_NEAR(eval.theta_bar(1), 2.0, 1e-12);  // wrapped
  const Vector s = eval.state();
  ASSERT_EQ(s.size(), 4);
  EXPECT_NEAR(s(3), eval.h(1), 0.0);
}

// Generated functions for a 3-robot chain (docs/observer_design.md): D(xi-p+alpha tb), D(eta-q+beta tb), 1'(eta-q+beta
// tb).
Matrix chainH(double alpha, double beta)
{
  Matrix d(2, 3);
  d << 1, -1, 0, 0, 1, -1;
  Matrix h = Matrix::Zero(5, 9);
  h.block(0, 0, 2, 3) = d;
  h.block(0, 6, 2, 3) = alpha * d;
  h.block(2, 3, 2, 3) = d;
  h.block(2, 6, 2, 3) = beta * d;
  h.block(4, 3, 1, 3).setOnes();
  h.block(4, 6, 1, 3).setConstant(beta);
  return h;
}

std::vector<Pose2D> inFormation(const Matrix& offsets, const PathSegment& segment, double along)
{
  std::vector<Pose2D> poses;
  const double c = std::cos(segment.heading), s = std::sin(segment.heading);
  for (int j = 0; j < offsets.rows(); ++j)
  {
    const double p = offsets(j, 0) + along, q = offsets(j, 1);
    poses.push_back({segment.point_x + c * p - s * q, segment.point_y + s * p + c * q, segment.heading});
  }
  return poses;
}

TEST(PlatoonFunctions, GeneratedFunctionsVanishInFormationAtAnyHeading)
{
  Matrix offsets(3, 2);
  offsets << 0.0, 0.0, -0.8, 0.8, -0.8, -0.8;
  const PathSegment segment{0.7, 1.5, -2.0};
  const auto poses = inFormation(offsets, segment, 12.3);
  const PlatoonEvaluation eval = evaluatePlatoon(chainH(0.1, 0.12), offsets, segment, poses);
  EXPECT_LT(eval.h.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(eval.theta_bar.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(eval.xi(1), 12.3 - 0.8, 1e-12);
  // One robot 0.1 m to the left of its slot and turned by 0.2 rad: eta and theta_bar terms.
  auto moved = poses;
  moved[1].x += -std::sin(0.7) * 0.1;
  moved[1].y += std::cos(0.7) * 0.1;
  moved[1].theta += 0.2;
  const PlatoonEvaluation off = evaluatePlatoon(chainH(0.1, 0.12), offsets, segment, moved);
  EXPECT_NEAR(off.h(0), -0.1 * 0.2, 1e-12);           // -(alpha tb_2)
  EXPECT_NEAR(off.h(2), -(0.1 + 0.12 * 0.2), 1e-12);  // -(eta_2 - q_2 + beta tb_2)
  EXPECT_NEAR(off.h(3), 0.1 + 0.12 * 0.2, 1e-12);
  EXPECT_NEAR(off.h(4), 0.1 + 0.12 * 0.2, 1e-12);
}

Design chainDesign()
{
  Design design;
  design.robots = {"a", "b", "c"};
  design.platoon_functions.H = chainH(0.0, 0.12);
  Matrix wedge(3, 2), line(3, 2);
  wedge << 0.0, 0.0, -0.8, 0.8, -0.8, -0.8;
  line << 0.0, 0.0, 0.0, 1.0, 0.0, -1.0;
  design.shapes.push_back({"wedge", wedge});
  design.shapes.push_back({"line", line});
  return design;
}

TEST(Schedule, ShapeChangeShiftsOnlyTheOffsets)
{
  const Design design = chainDesign();
  FormationState state{"wedge", PathSegment{0.3, 1.0, 2.0}, 0};
  const auto poses = inFormation(design.shapeOffsets("wedge"), state.segment, 4.0);
  FormationEvent event;
  event.shape = "line";
  EventJump jump;
  std::string error;
  ASSERT_TRUE(applyFormationEvent(design, event, poses, &state, &jump, &error)) << error;
  EXPECT_EQ(state.shape, "line");
  EXPECT_EQ(state.event_id, 1);
  EXPECT_DOUBLE_EQ(state.segment.point_x, 1.0);
  EXPECT_DOUBLE_EQ(state.segment.heading, 0.3);
  EXPECT_DOUBLE_EQ(jump.heading_change, 0.0);
  // h was 0 in the wedge; now it is -H [dp; dq; 0] with dp, dq the offset change.
  Vector dpq = Vector::Zero(9);
  for (int j = 0; j < 3; ++j)
  {
    dpq(j) = design.shapeOffsets("line")(j, 0) - design.shapeOffsets("wedge")(j, 0);
    dpq(3 + j) = design.shapeOffsets("line")(j, 1) - design.shapeOffsets("wedge")(j, 1);
  }
  EXPECT_LT((jump.h + design.H() * dpq).cwiseAbs().maxCoeff(), 1e-12);
  const PlatoonEvaluation after = evaluatePlatoon(design.H(), design.shapeOffsets("line"), state.segment, poses);
  EXPECT_LT((after.h - jump.h).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Schedule, HeadingChangeStartsTheNewLineAtTheFormation)
{
  const Design design = chainDesign();
  Vector h_after[2];
  for (int run = 0; run < 2; ++run)
  {
    const double along = run == 0 ? 0.0 : 50.0;  // how far the formation has travelled on the old line
    FormationState state{"wedge", PathSegment{0.0, 0.0, 0.0}, 3};
    auto poses = inFormation(design.shapeOffsets("wedge"), state.segment, along);
    poses[2].y += 0.05;  // not exactly in formation
    FormationEvent event;
    event.has_heading = true;
    event.heading = 0.7;
    EventJump jump;
    std::string error;
    ASSERT_TRUE(applyFormationEvent(design, event, poses, &state, &jump, &error)) << error;
    EXPECT_EQ(state.event_id, 4);
    EXPECT_NEAR(state.segment.point_x, along, 1e-12);  // mean of xi_j - p_j
    EXPECT_NEAR(state.segment.point_y, 0.0, 1e-12);
    EXPECT_NEAR(jump.heading_change, 0.7, 1e-12);
    h_after[run] = evaluatePlatoon(design.H(), design.shapeOffsets("wedge"), state.segment, poses).h;
  }
  // The lateral functions after the turn do not depend on the distance travelled before it.
  EXPECT_LT((h_after[0] - h_after[1]).cwiseAbs().maxCoeff(), 1e-9);
  // A turn back by more than pi wraps the heading change.
  FormationState state{"wedge", PathSegment{3.0, 0.0, 0.0}, 0};
  FormationEvent event;
  event.has_heading = true;
  event.heading = -3.0;
  EventJump jump;
  std::string error;
  ASSERT_TRUE(applyFormationEvent(design, event, inFormation(design.shapeOffsets("wedge"), state.segment, 1.0), &state,
                                  &jump, &error));
  EXPECT_NEAR(jump.heading_change, 2.0 * M_PI - 6.0, 1e-12);
}

TEST(Schedule, BadEventsLeaveTheStateUnchanged)
{
  const Design design = chainDesign();
  FormationState state{"wedge", PathSegment{0.0, 0.0, 0.0}, 2};
  const auto poses = inFormation(design.shapeOffsets("wedge"), state.segment, 1.0);
  EventJump jump;
  std::string error;
  FormationEvent unknown;
  unknown.shape = "circle";
  EXPECT_FALSE(applyFormationEvent(design, unknown, poses, &state, &jump, &error));
  EXPECT_NE(error.find("circle"), std::string::npos);
  FormationEvent nan_heading;
  nan_heading.has_heading = true;
  nan_heading.heading = std::nan("");
  EXPECT_FALSE(applyFormationEvent(design, nan_heading, poses, &state, &jump, &error));
  EXPECT_FALSE(applyFormationEvent(design, FormationEvent(), {poses[0]}, &state, &jump, &error));
  EXPECT_EQ(state.shape, "wedge");
  EXPECT_EQ(state.event_id, 2);
}

TEST(Schedule, CursorHandsOutEachEntryOnceAndMergesSimultaneousOnes)
{
  std::vector<ScheduleEntry> entries(4);
  entries[0] = {0.0, std::string("wedge"), std::nullopt};
  entries[1] = {40.0, std::string("line"), std::nullopt};
  entries[2] = {40.0, std::nullopt, 0.7};
  entries[3] = {60.0, std::nullopt, 1.0};
  ScheduleCursor cursor(entries);
  FormationEvent event;
  EXPECT_TRUE(cursor.takeDue(0.0, &event));
  EXPECT_EQ(event.shape, "wedge");
  EXPECT_FALSE(event.has_heading);
  EXPECT_FALSE(cursor.takeDue(39.99, &event));
  EXPECT_DOUBLE_EQ(cursor.nextTime(), 40.0);
  EXPECT_TRUE(cursor.takeDue(45.0, &event));
  EXPECT_EQ(event.shape, "line");
  EXPECT_TRUE(event.has_heading);
  EXPECT_DOUBLE_EQ(event.heading, 0.7);
  EXPECT_FALSE(cursor.takeDue(45.0, &event));
  EXPECT_TRUE(cursor.takeDue(1000.0, &event));
  EXPECT_TRUE(event.shape.empty());
  EXPECT_TRUE(cursor.finished());
  EXPECT_TRUE(std::isinf(cursor.nextTime()));
}

}  // namespace
}  // namespace formation_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
