// The design switch on the runtime's side, with designs the supervisor makes (docs/dropout.md): the broadcaster's
// encoder switching to a design for fewer robots and back (sequence, shape and events carried over, counters
// restarted), a rejoining robot's slot placed where it is and ramped to its own at the join speeds with every step a
// known jump of h (an observer fed through the tracker sees no step), and the controllers' DesignSwitch decisions.
#include <formation_supervisor/redesign.h>

#include <formation_control/broadcast_tracker.h>
#include <formation_control/design.h>
#include <formation_control/observer_controller.h>
#include <formation_control/platoon_broadcast.h>
#include <formation_control/platoon_functions.h>

#include "scenario_sets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace formation_supervisor
{
namespace
{
using formation_control::BroadcastTracker;
using formation_control::DesignSwitch;
using formation_control::PlatoonBroadcast;
using formation_control::PlatoonBroadcastEncoder;
using formation_control::Pose2D;
using formation_control::Vector;

const std::vector<std::string> TEAM = {"robot1", "robot2", "robot3", "robot4", "robot5"};
const std::vector<std::string> WITHOUT_3 = {"robot1", "robot2", "robot4", "robot5"};

RedesignResult designFor(const std::vector<std::string>& robots, int version)
{
  const RedesignResult r = redesignFor(loadScenario("turn5"), robots, version);
  EXPECT_TRUE(r.ok()) << r.error;
  return r;
}

/// turn5's line (q = 2, 1, 0, -1, -2) at along-track x on the path y = 0, heading 0, every robot on its slot.
std::vector<Pose2D> lineAt(double x, const std::vector<std::string>& robots)
{
  std::vector<Pose2D> poses;
  for (const std::string& robot : robots)
  {
    const int i = robot.back() - '1';
    poses.push_back(Pose2D{x, 2.0 - i, 0.0});
  }
  return poses;
}

TEST(DesignSwitch, TheEncoderSwitchesToFewerRobotsAndBackKeepingSequenceShapeAndEvents)
{
  const RedesignResult full = designFor(TEAM, 1);
  const RedesignResult four = designFor(WITHOUT_3, 2);
  PlatoonBroadcastEncoder encoder(full.design, formation_control::initialFormationState(full.design, "line", 0, 0));
  PlatoonBroadcast b = encoder.encode(1.0, lineAt(0.0, TEAM), nullptr);
  formation_control::FormationEvent turn;
  turn.has_heading = true;
  turn.heading = 0.3;
  encoder.queueCommand(1, turn);
  b = encoder.encode(1.05, lineAt(0.0125, TEAM), nullptr);
  ASSERT_EQ(b.event_id, 1u);
  encoder.switchDesign(four.design, 2);
  const PlatoonBroadcast after = encoder.encode(1.1, lineAt(0.025, WITHOUT_3), nullptr);
  EXPECT_EQ(after.design_version, 2u);
  EXPECT_EQ(after.sequence, b.sequence + 1);
  EXPECT_EQ(after.robots, WITHOUT_3);
  EXPECT_EQ(after.event_id, 1u);  // no new event
  EXPECT_FALSE(after.event);
  EXPECT_DOUBLE_EQ(after.path_heading, 0.3);  // the path the formation was on
  EXPECT_EQ(after.theta_bar.size(), 4u);
  EXPECT_EQ(after.h.size(), static_cast<std::size_t>(four.design.functionCount()));
  EXPECT_EQ(after.wrap_turns, std::vector<int32_t>(4, 0));
  EXPECT_EQ(after.event_jump_h_total, std::vector<double>(after.h.size(), 0.0));
  EXPECT_EQ(formation_control::findBroadcastMismatch(four.design, after), "");
  // The same broadcast judged by a tracker of the new design starts a run; one of the old design is refused.
  BroadcastTracker four_tracker(four.design, 0.05, 0.3);
  EXPECT_TRUE(four_tracker.offer(after, 1.1).initialise);
  BroadcastTracker old_tracker(full.design, 0.05, 0.3);
  EXPECT_EQ(old_tracker.offer(after, 1.1).action, formation_control::BroadcastDecision::Action::STOP);
}

TEST(DesignSwitch, AnUnfitDesignIsRefusedAndNothingChanges)
{
  const RedesignResult full = designFor(TEAM, 1);
  RedesignResult four = designFor(WITHOUT_3, 2);
  PlatoonBroadcastEncoder encoder(full.design, formation_control::initialFormationState(full.design, "line", 0, 0));
  encoder.encode(1.0, lineAt(0.0, TEAM), nullptr);
  four.design.shapes.front().name = "column";  // the active shape is missing
  EXPECT_THROW(encoder.switchDesign(four.design, 2), std::invalid_argument);
  EXPECT_EQ(encoder.designVersion(), 0u);
  EXPECT_EQ(encoder.encode(1.05, lineAt(0.0125, TEAM), nullptr).robots, TEAM);
}

TEST(DesignSwitch, ARejoiningRobotIsPlacedWhereItIsAndItsSlotRampsHomeAsKnownJumps)
{
  const RedesignResult four = designFor(WITHOUT_3, 1);
  const RedesignResult full = designFor(TEAM, 2);
  PlatoonBroadcastEncoder encoder(four.design, formation_control::initialFormationState(four.design, "line", 0, 0));
  encoder.setJoinSpeeds(0.5, 0.25);
  encoder.encode(1.0, lineAt(10.0, WITHOUT_3), nullptr);
  encoder.switchDesign(full.design, 2);
  // robot3 is 4 m behind and 1 m right of its slot; the others are on theirs, at rest.
  std::vector<Pose2D> poses = lineAt(10.0, TEAM);
  poses[2].x -= 4.0;
  poses[2].y -= 1.0;
  double t = 1.05;
  const PlatoonBroadcast first = encoder.encode(t, poses, nullptr);
  // Placed where it is: the broadcast shows the formation as it is, no error for anyone.
  for (double h : first.h)
  {
    EXPECT_NEAR(h, 0.0, 1e-9);
  }
  EXPECT_NEAR(encoder.state().slot_shift(2, 0), -4.0, 1e-9);
  EXPECT_NEAR(encoder.state().slot_shift(2, 1), -1.0, 1e-9);
  // The ramp: a straight line in the path frame, both components done together after max(4 / 0.5, 1 / 0.25) = 8 s.
  BroadcastTracker tracker(full.design, 0.05, 0.3);
  ASSERT_TRUE(tracker.offer(first, t).initialise);
  Vector jumps = Vector::Zero(static_cast<int>(first.theta_bar.size() + first.h.size()));
  PlatoonBroadcast b = first;
  for (int step = 1; step <= 100; ++step)  // 5 s
  {
    t += 0.05;
    b = encoder.encode(t, poses, nullptr);
    const auto decision = tracker.offer(b, t);
    ASSERT_EQ(decision.action, formation_control::BroadcastDecision::Action::USE);
    jumps += decision.state_jump;
  }
  EXPECT_NEAR(encoder.state().slot_shift(2, 0), -4.0 * 3.0 / 8.0, 1e-9);
  EXPECT_NEAR(encoder.state().slot_shift(2, 1), -1.0 * 3.0 / 8.0, 1e-9);
  EXPECT_EQ(b.event_id, first.event_id);  // not a schedule event
  // At fixed poses every change of S is the ramp's, and the jumps the tracker reports explain it exactly.
  const Vector change = formation_control::platoonState(b) - formation_control::platoonState(first);
  EXPECT_GT(change.cwiseAbs().maxCoeff(), 0.5);
  EXPECT_LT((jumps - change).cwiseAbs().maxCoeff(), 1e-9);
  for (int step = 0; step < 80; ++step)  // 4 s more: done
  {
    t += 0.05;
    b = encoder.encode(t, poses, nullptr);
  }
  EXPECT_EQ(encoder.state().slot_shift.size(), 0);
  // Now robot3's own slot counts: 4 m behind and 1 m right shows in h like on a formation that never lost it.
  PlatoonBroadcastEncoder fresh(full.design, formation_control::initialFormationState(full.design, "line", 0, 0));
  const PlatoonBroadcast reference = fresh.encode(t, poses, nullptr);
  for (std::size_t k = 0; k < b.h.size(); ++k)
  {
    EXPECT_NEAR(b.h[k], reference.h[k], 1e-9);
  }
}

TEST(DesignSwitch, ControllersSwitchAtTheBroadcastThatCarriesTheirDesign)
{
  const RedesignResult four = designFor(WITHOUT_3, 1);
  DesignSwitch robot2("robot2");
  DesignSwitch robot3("robot3");
  EXPECT_EQ(robot2.onBroadcast(0).kind, DesignSwitch::Step::Kind::SAME);
  // A broadcast of a design not received yet: hold.
  const DesignSwitch::Step early = robot2.onBroadcast(1);
  EXPECT_EQ(early.kind, DesignSwitch::Step::Kind::WAITING);
  EXPECT_NE(early.reason.find("design version 1"), std::string::npos) << early.reason;
  EXPECT_EQ(robot2.offer(1, WITHOUT_3, four.design_yaml), "");
  EXPECT_EQ(robot3.offer(1, WITHOUT_3, four.design_yaml), "");
  EXPECT_EQ(robot2.onBroadcast(0).kind, DesignSwitch::Step::Kind::SAME);  // still the old one until it is broadcast
  const DesignSwitch::Step now = robot2.onBroadcast(1);
  ASSERT_EQ(now.kind, DesignSwitch::Step::Kind::SWITCH);
  EXPECT_EQ(now.design->robots, WITHOUT_3);
  EXPECT_EQ(robot2.onBroadcast(1).kind, DesignSwitch::Step::Kind::SAME);
  EXPECT_EQ(robot2.version(), 1u);
  const DesignSwitch::Step out = robot3.onBroadcast(1);
  EXPECT_EQ(out.kind, DesignSwitch::Step::Kind::LEFT_OUT);
  EXPECT_EQ(out.reason, "not in design version 1");
  EXPECT_EQ(robot3.onBroadcast(1).kind, DesignSwitch::Step::Kind::LEFT_OUT);
  // Refusals keep what the controller has.
  EXPECT_NE(robot2.offer(1, WITHOUT_3, four.design_yaml).find("not newer"), std::string::npos);
  EXPECT_NE(robot2.offer(2, WITHOUT_3, "robots: [robot1").find("design version 2 refused"), std::string::npos);
  EXPECT_NE(robot2.offer(2, TEAM, four.design_yaml).find("not the update's robots"), std::string::npos);
  EXPECT_EQ(robot2.onBroadcast(1).kind, DesignSwitch::Step::Kind::SAME);
}

TEST(DesignSwitch, TheBroadcastersAndTheBaselinesSwitchCheckTheTeamAndReadWhatTheyNeed)
{
  // The broadcaster's: every robot, the header only, the team's robots in its order.
  const RedesignResult four = designFor(WITHOUT_3, 1);
  DesignSwitch broadcaster("", 0, TEAM, formation_control::ReadOptions::headerOnly());
  EXPECT_EQ(broadcaster.offer(1, WITHOUT_3, four.design_yaml), "");
  const DesignSwitch::Step now = broadcaster.onBroadcast(1);
  ASSERT_EQ(now.kind, DesignSwitch::Step::Kind::SWITCH);
  EXPECT_EQ(now.design->robots, WITHOUT_3);
  EXPECT_EQ(now.design->functionCount(), four.design.functionCount());
  for (const auto& observer : now.design->observers)
  {
    EXPECT_TRUE(observer.method.empty());  // the robots' blocks are the controllers' to read
  }
  // The centralised baseline's: the whole file (F and every block), the same team rule.
  DesignSwitch baseline("", 0, TEAM);
  EXPECT_EQ(baseline.offer(1, WITHOUT_3, four.design_yaml), "");
  const DesignSwitch::Step whole = baseline.onBroadcast(1);
  ASSERT_EQ(whole.kind, DesignSwitch::Step::Kind::SWITCH);
  for (const auto& observer : whole.design->observers)
  {
    EXPECT_FALSE(observer.method.empty());
  }
  // A robot outside the team, or the team's robots out of order: refused, nothing changes.
  DesignSwitch strict("", 0, TEAM);
  const std::vector<std::string> stranger = {"robot1", "robot2", "robot9"};
  EXPECT_NE(strict.offer(1, stranger, four.design_yaml).find("robot 'robot9' is not in the team"), std::string::npos);
  const std::vector<std::string> swapped = {"robot2", "robot1", "robot4", "robot5"};
  EXPECT_NE(strict.offer(1, swapped, four.design_yaml).find("not in the team's order"), std::string::npos);
  EXPECT_EQ(strict.onBroadcast(1).kind, DesignSwitch::Step::Kind::WAITING);
  EXPECT_EQ(strict.offer(1, WITHOUT_3, four.design_yaml), "");
}

TEST(DesignSwitch, TheFirstCommandOfANewDesignMovesNoMoreThanTheAccelerationLimits)
{
  // A controller re-initialised on the new design (z = L pinv(C) y) starts from the last applied command.
  const RedesignResult four = designFor(WITHOUT_3, 1);
  formation_control::ObserverController controller(four.design, four.design.robotIndex("robot2"));
  const formation_control::VelocityCommand before{0.25, 0.0};
  controller.resetApplied(before);
  // A measurement far off the formation: the demand is large, the first command only what 0.05 s allows.
  Vector y = Vector::Constant(controller.measurementCount(), 0.8);
  const auto step = controller.step(y, 0.05);
  EXPECT_LE(std::abs(step.applied.linear - before.linear), four.design.limits.max_linear_acceleration * 0.05 + 1e-12);
  EXPECT_LE(std::abs(step.applied.angular - before.angular),
            four.design.limits.max_angular_acceleration * 0.05 + 1e-12);
  EXPECT_GT(std::abs(step.demand.linear - before.linear) + std::abs(step.demand.angular),
            four.design.limits.max_linear_acceleration * 0.05);
}

}  // namespace
}  // namespace formation_supervisor
