// Closed loop on a constant arc, ROS-free: the real design_formation designs a wedge on a circular track; three
// unicycles driven by the runtime's decentralised observer controllers (each with its own projection for its
// heading error and its lane's feed-forward) and the broadcaster's encoder (Frenet platoon functions, mode)
// must converge to the formation exactly: the error decays to zero, not to a bias. Without the lane
// feed-forward (the straight-path nominal (a, 0)) the same loop settles on a bias: the test can fail.
#include "formation_control/observer_controller.h"
#include "formation_control/platoon_broadcast.h"
#include "formation_control/platoon_functions.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>

namespace formation_control
{
namespace
{
// A full circle of radius 1.5 m (a square whose corners' arcs use up every side), counter-clockwise.
const char* const CIRCLE_SPEC = R"(name: circle3
robots: [robot1, robot2, robot3]
nominal_speed: 0.25
path_heading: 0.0
platoon_functions: {tree: chain, alpha: 0.0, beta: 0.12}
shapes:
  wedge: [[0.6, 0.0], [-0.3, 0.6], [-0.3, -0.6]]
controller: {method: lqr, q: 1.0, r: [20.0, 2.0]}
observer: {method: auto}
limits: {max_linear_speed: 0.75, max_angular_speed: 1.5}
scenario:
  track: {waypoints: [[-1.5, -1.5], [1.5, -1.5], [1.5, 1.5], [-1.5, 1.5]], corner_radius: 1.5, closed: true}
)";

const char* const RECTANGLE_SPEC = R"(name: rectangle3
robots: [robot1, robot2, robot3]
nominal_speed: 0.25
path_heading: 0.0
platoon_functions: {tree: chain, alpha: 0.0, beta: 0.12}
shapes:
  column: [[0.8, 0.0], [0.0, 0.0], [-0.8, 0.0]]
  wedge: [[0.6, 0.0], [-0.3, 0.6], [-0.3, -0.6]]
controller: {method: lqr, q: 1.0, r: [20.0, 2.0]}
observer: {method: auto}
limits: {max_linear_speed: 0.75, max_angular_speed: 1.5}
scenario:
  track: {waypoints: [[-2.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-2.5, 1.5]], corner_radius: 1.2, closed: true}
)";

Design designSpec(const char* spec_text)
{
  char dir_template[] = "/tmp/track_loop_XXXXXX";
  const std::string dir = mkdtemp(dir_template);
  const std::string spec = dir + "/spec.yaml";
  const std::string design = dir + "/design.yaml";
  std::ofstream(spec) << spec_text;
  const std::string command = std::string(DESIGN_FORMATION_BIN) + " " + spec + " -o " + design + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
  return formation_design::loadDesign(design);
}

/// [s] the robots start at rest: the first seconds (speeding up to a, the observers settling) are not judged.
constexpr double START_TRANSIENT = 10.0;

/// max(|h|, |theta_bar|) of a broadcast: the formation error the system tests judge.
double formationError(const PlatoonBroadcast& b)
{
  double error = 0.0;
  for (const double theta : b.theta_bar)
  {
    error = std::max(error, std::abs(theta));
  }
  for (const double h : b.h)
  {
    error = std::max(error, std::abs(h));
  }
  return error;
}

struct LoopResult
{
  double final_error = 0.0;  ///< max(|h|, |theta_bar|) over the last 10 s
  double worst_error = 0.0;  ///< max(|h|, |theta_bar|) after START_TRANSIENT
  int mode = -1;             ///< the broadcast's mode at the end
  std::set<int> modes;       ///< every mode the broadcast used
  double worst_observer_gap = 0.0;
};

/// Simulates the unicycles (exact integration of constant (v, omega) over dt) for `duration` [s].
LoopResult runLoop(const Design& design, bool feed_forward, double duration, const std::string& shape = "wedge",
                   std::vector<Pose2D> poses = {{0.65, -1.45, 0.15}, {-0.2, -0.95, -0.1}, {-0.35, -2.05, 0.1}})
{
  const double dt = 0.05;
  const Track track = Track::build(*design.scenario.track);
  PlatoonBroadcastEncoder encoder(design, initialFormationState(design, shape, 0.0, 0.0));
  std::vector<ObserverController> controllers;
  std::vector<ArcLengthFollower> own(3);
  for (int i = 0; i < 3; ++i)
  {
    controllers.emplace_back(design, i);
  }
  // Default: perturbed starts near the wedge's slots at the circle's bottom (s = 0 at (0, -1.5), heading 0).
  const Matrix& offsets = design.shapeOffsets(shape);
  LoopResult result;
  for (int step = 0; step * dt < duration; ++step)
  {
    const PlatoonBroadcast b = encoder.encode(step * dt, poses, nullptr);
    const double t = step * dt;
    const double error = formationError(b);
    if (t > duration - 10.0)
    {
      result.final_error = std::max(result.final_error, error);
    }
    if (t > START_TRANSIENT)
    {
      result.worst_error = std::max(result.worst_error, error);
    }
    result.mode = static_cast<int>(b.mode);
    result.modes.insert(result.mode);
    for (int i = 0; i < 3; ++i)
    {
      const FrenetPoint f = own[i].update(track, poses[i].x, poses[i].y);
      const Vector y = observerMeasurement(b, i, wrapAngle(poses[i].theta - f.heading));
      controllers[i].setMode(static_cast<int>(b.mode), y);
      if (feed_forward)
      {
        const double lane = offsets(i, 1);
        controllers[i].setNominal(laneNominal(
            design.nominal_speed, laneCurvature(track, design.limits, design.nominal_speed, f.s, lane), lane));
      }
      const ControllerStep c = controllers[i].step(y, dt);
      if (t > duration - 10.0 && controllers[i].order() > 0)
      {
        const Vector gap =
            controllers[i].observerState() - design.mode(static_cast<int>(b.mode)).observers[i].L * platoonState(b);
        result.worst_observer_gap = std::max(result.worst_observer_gap, gap.cwiseAbs().maxCoeff());
      }
      Pose2D& p = poses[i];
      const double v = c.applied.linear;
      const double w = c.applied.angular;
      if (std::abs(w) < 1e-9)
      {
        p.x += v * dt * std::cos(p.theta);
        p.y += v * dt * std::sin(p.theta);
      }
      else
      {
        p.x += v / w * (std::sin(p.theta + w * dt) - std::sin(p.theta));
        p.y -= v / w * (std::cos(p.theta + w * dt) - std::cos(p.theta));
      }
      p.theta = wrapAngle(p.theta + w * dt);
    }
  }
  return result;
}

TEST(TrackLoop, ErrorDecaysToZeroOnAConstantArc)
{
  const Design design = designSpec(CIRCLE_SPEC);
  ASSERT_TRUE(design.scenario.track.has_value());
  ASSERT_EQ(design.modeCount(), 2);  // straight (unused on a circle) and (wedge, 1/1.5)
  EXPECT_NEAR(design.track_modes[0].curvature, 1.0 / 1.5, 1e-12);
  EXPECT_TRUE(design.track_modes[0].verification.exact);
  const LoopResult exact = runLoop(design, true, 150.0);
  EXPECT_EQ(exact.mode, 1);
  EXPECT_LT(exact.final_error, 1e-5) << "the formation error must decay to zero on the arc";
  EXPECT_LT(exact.worst_observer_gap, 1e-5) << "z - L S on the arc (the observers are exact there)";
  // The straight-path nominal on the arc: the feedback must supply the turn rate and lane speeds, so S settles
  // where F S equals them: a bias.
  const LoopResult biased = runLoop(design, false, 150.0);
  EXPECT_GT(biased.final_error, 0.05);
  std::printf(
      "circle R = 1.5 m, wedge: error over the last 10 s %.3g (observer gap %.3g); without the lane "
      "feed-forward %.3g\n",
      exact.final_error, exact.worst_observer_gap, biased.final_error);
}

TEST(TrackLoop, AFormationInItsSlotsStaysThereOnStraightsAndArcsAlike)
{
  // Two laps of a rounded rectangle (R = 1.2 m) from the exact slots at the nominal speed: the broadcast switches
  // between the straight mode and the shape's arc mode at every joint, and the error stays near zero (the ramped
  // feed-forward at the joints is all that moves the robots off their slots).
  const Design design = designSpec(RECTANGLE_SPEC);
  ASSERT_EQ(design.modeCount(), 3);
  const Track track = Track::build(*design.scenario.track);
  const double lap_time = track.length() / design.nominal_speed;
  for (const std::string shape : {"column", "wedge"})
  {
    std::vector<Pose2D> poses;
    const Matrix& offsets = design.shapeOffsets(shape);
    for (int i = 0; i < 3; ++i)
    {
      const TrackPoint slot = trackSlot(track, 0.5, offsets(i, 0), offsets(i, 1));
      poses.push_back({slot.x, slot.y, slot.heading});
    }
    LoopResult run = runLoop(design, true, 2.0 * lap_time, shape, poses);
    EXPECT_EQ(run.modes, (std::set<int>{0, design.modeIndex(shape, 1.0 / 1.2)})) << shape;
    EXPECT_LT(run.worst_error, shape == "column" ? 0.01 : 0.03) << shape;
    std::printf("rectangle, %s from its slots, two laps: worst formation error after 10 s %.3g\n", shape.c_str(),
                run.worst_error);
  }
}

}  // namespace
}  // namespace formation_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
