// The /platoon/state protocol without ROS: the broadcaster's encoder (events, wraps, sequence numbers) and the
// controllers' tracker (validation, duplicates and reordering, gaps, jumps), and the two together.
#include "formation_control/broadcast_tracker.h"
#include "formation_control/design.h"
#include "formation_control/observer_controller.h"
#include "formation_control/parameter_rules.h"
#include "formation_control/platoon_broadcast.h"
#include "formation_control/platoon_functions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <limits>

namespace formation_control
{
namespace
{
using Action = BroadcastDecision::Action;
constexpr double kPeriod = 0.05;  // [s]
constexpr double kTimeout = 0.3;  // [s]

Design paperDesign()
{
  Design design;
  std::string error;
  EXPECT_TRUE(loadDesignFile(std::string(FIXTURE_DIR) + "/paper_section4_p1.yaml", &design, &error)) << error;
  return design;
}

FormationState initialState()
{
  FormationState state;
  state.shape = "paper";
  state.segment = PathSegment{0.0, 0.0, 0.0};
  return state;
}

// S = [theta_bar; h] of what the broadcaster evaluates on `poses` (the broadcast's own numbers).
Vector stateOf(const PlatoonBroadcast& b)
{
  return platoonState(b);
}

// The part of a change of S that the motion of turning in place by `turn` [rad] per robot explains: theta_bar
// moves by turn, h by H's theta_bar columns times turn (xi and eta are unchanged).
Vector turningInPlace(const Design& design, const Vector& turn)
{
  Vector s(design.stateCount());
  s << turn, design.H().rightCols(design.robotCount()) * turn;
  return s;
}

// A valid broadcast of the paper design, 1 s after the epoch, sequence `sequence`.
PlatoonBroadcast validBroadcast(const Design& design, uint32_t sequence)
{
  PlatoonBroadcastEncoder encoder(design, initialState());
  PlatoonBroadcast b = encoder.encode(1.0, {{0.0, 0.0, 0.4}, {-1.0, 0.5, 0.0}}, nullptr);
  b.sequence = sequence;
  b.stamp = 1.0 + 0.05 * sequence;
  return b;
}

TEST(BroadcastEncoder, NumbersBroadcastsFromOneAndFillsEveryArray)
{
  const Design design = paperDesign();
  PlatoonBroadcastEncoder encoder(design, initialState());
  const std::vector<Pose2D> poses{{0.0, 0.0, 0.4}, {-1.0, 0.5, 0.0}};
  for (uint32_t k = 1; k <= 3; ++k)
  {
    const PlatoonBroadcast b = encoder.encode(0.05 * k, poses, nullptr);
    EXPECT_EQ(b.sequence, k);
    EXPECT_EQ(findBroadcastMismatch(design, b), "") << "broadcast " << k;
    EXPECT_EQ(b.robots, design.robots);
    EXPECT_EQ(b.event_id, 0u);
    EXPECT_FALSE(b.event);
    EXPECT_DOUBLE_EQ(b.event_stamp, 0.05);  // event 0: the first broadcast
  }
  EXPECT_THROW(PlatoonBroadcastEncoder(design, FormationState{"no_such_shape", {}, 0}), std::invalid_argument);
}

TEST(BroadcastEncoder, CountsWrapsOfThetaBarInBothDirections)
{
  const Design design = paperDesign();
  PlatoonBroadcastEncoder encoder(design, initialState());
  // robot1 turns through +pi (theta_bar drops from near pi to near -pi: the wrap added -2 pi), then back; robot2
  // through -pi (the wrap added +2 pi), then back.
  const double angles1[] = {3.10, -3.13, 3.11};
  const double angles2[] = {-3.12, 3.12, -3.10};
  const int turns1[] = {0, -1, 0};
  const int turns2[] = {0, 1, 0};
  for (int k = 0; k < 3; ++k)
  {
    const PlatoonBroadcast b = encoder.encode(0.05 * (k + 1), {{0, 0, angles1[k]}, {-1, 0.5, angles2[k]}}, nullptr);
    EXPECT_EQ(b.wrap_turns[0], turns1[k]) << "broadcast " << k;
    EXPECT_EQ(b.wrap_turns[1], turns2[k]) << "broadcast " << k;
    const double expected_wrap1 = k == 0 ? 0.0 : 2.0 * M_PI * (turns1[k] - turns1[k - 1]);
    const double expected_wrap2 = k == 0 ? 0.0 : 2.0 * M_PI * (turns2[k] - turns2[k - 1]);
    EXPECT_NEAR(b.wrap_theta_bar[0], expected_wrap1, 1e-12);
    EXPECT_NEAR(b.wrap_theta_bar[1], expected_wrap2, 1e-12);
    const Vector wrap_h = design.H().rightCols(2) * Eigen::Vector2d(expected_wrap1, expected_wrap2);
    EXPECT_NEAR(b.wrap_h[0], wrap_h(0), 1e-12);
    EXPECT_NEAR(b.wrap_h[1], wrap_h(1), 1e-12);
  }
}

TEST(BroadcastEncoder, MergesTheCommandsOfOnePeriodIntoOneEvent)
{
  const Design design = paperDesign();
  PlatoonBroadcastEncoder encoder(design, initialState());
  const std::vector<Pose2D> poses{{0.3, 0.1, 0.2}, {-0.8, 0.4, -0.1}};
  encoder.encode(0.05, poses, nullptr);
  EXPECT_TRUE(encoder.queueCommand(1, FormationEvent{"shifted", false, 0.0}));
  EXPECT_TRUE(encoder.queueCommand(2, FormationEvent{"", true, 0.5}));
  EXPECT_FALSE(encoder.queueCommand(2, FormationEvent{"", true, 0.9}));  // a latched re-delivery
  EXPECT_FALSE(encoder.queueCommand(1, FormationEvent{"paper", false, 0.0}));
  std::vector<CommandOutcome> outcomes;
  const PlatoonBroadcast b = encoder.encode(0.10, poses, &outcomes);
  ASSERT_EQ(outcomes.size(), 2u);
  EXPECT_EQ(outcomes[0].kind, CommandOutcome::Kind::APPLIED);
  EXPECT_EQ(outcomes[1].kind, CommandOutcome::Kind::APPLIED);
  EXPECT_TRUE(b.event);
  EXPECT_EQ(b.event_id, 1u);
  EXPECT_DOUBLE_EQ(b.event_stamp, 0.10);
  EXPECT_EQ(b.shape, "shifted");
  EXPECT_NEAR(b.path_heading, 0.5, 1e-15);
  EXPECT_NEAR(b.event_heading_change, 0.5, 1e-15);
  // The same two events applied one after the other by the schedule geometry: the jumps add up.
  FormationState state = initialState();
  EventJump first, second;
  std::string error;
  ASSERT_TRUE(applyFormationEvent(design, FormationEvent{"shifted", false, 0.0}, poses, &state, &first, &error));
  ASSERT_TRUE(applyFormationEvent(design, FormationEvent{"", true, 0.5}, poses, &state, &second, &error));
  for (int j = 0; j < 2; ++j)
  {
    EXPECT_NEAR(b.event_jump_h[j], first.h(j) + second.h(j), 1e-12);
    EXPECT_NEAR(b.event_jump_h_total[j], first.h(j) + second.h(j), 1e-12);  // no wraps here
  }
  // The next broadcast carries the event's fields but is not an event.
  const PlatoonBroadcast next = encoder.encode(0.15, poses, nullptr);
  EXPECT_FALSE(next.event);
  EXPECT_EQ(next.event_id, 1u);
  EXPECT_DOUBLE_EQ(next.event_stamp, 0.10);
}

TEST(BroadcastEncoder, ReportsRejectedAndNoOpCommandsAndKeepsTheFormation)
{
  const Design design = paperDesign();
  PlatoonBroadcastEncoder encoder(design, initialState());
  const std::vector<Pose2D> poses{{0.0, 0.0, 0.0}, {-1.0, 0.5, 0.0}};
  encoder.encode(0.05, poses, nullptr);
  encoder.queueCommand(1, FormationEvent{"no_such_shape", false, 0.0});
  encoder.queueCommand(2, FormationEvent{"paper", false, 0.0});
  std::vector<CommandOutcome> outcomes;
  const PlatoonBroadcast b = encoder.encode(0.10, poses, &outcomes);
  ASSERT_EQ(outcomes.size(), 2u);
  EXPECT_EQ(outcomes[0].kind, CommandOutcome::Kind::REJECTED);
  EXPECT_NE(outcomes[0].message.find("no_such_shape"), std::string::npos) << outcomes[0].message;
  EXPECT_EQ(outcomes[1].kind, CommandOutcome::Kind::UNCHANGED);
  EXPECT_FALSE(b.event);
  EXPECT_EQ(b.event_id, 0u);
  EXPECT_EQ(b.shape, "paper");
}

// Feeds the tracker the broadcasts in `used` (indices into `broadcasts`) and checks that each decision's jump,
// plus what turning in place explains, is exactly the change of S between the used broadcasts.
void expectJumpsExplainS(const Design& design, const std::vector<PlatoonBroadcast>& broadcasts,
                         const std::vector<std::vector<Pose2D>>& poses, const std::vector<int>& used)
{
  BroadcastTracker tracker(design, kPeriod, kTimeout);
  int last = -1;
  for (int index : used)
  {
    const PlatoonBroadcast& b = broadcasts[index];
    const BroadcastDecision decision = tracker.offer(b, b.stamp);
    ASSERT_EQ(decision.action, Action::USE) << decision.reason;
    if (last < 0)
    {
      EXPECT_TRUE(decision.initialise);
    }
    else
    {
      EXPECT_FALSE(decision.initialise);
      EXPECT_EQ(decision.missed, static_cast<uint32_t>(index - last - 1));
      EXPECT_EQ(decision.new_events, b.event_id - broadcasts[last].event_id);
      Vector turn(design.robotCount());
      for (int j = 0; j < design.robotCount(); ++j)
      {
        turn(j) = poses[index][j].theta - poses[last][j].theta;  // the poses' headings are not wrapped
      }
      const Vector unexplained =
          stateOf(b) - stateOf(broadcasts[last]) - decision.state_jump - turningInPlace(design, turn);
      EXPECT_LT(unexplained.cwiseAbs().maxCoeff(), 1e-9)
          << "from broadcast " << last << " to " << index << ": " << unexplained.transpose();
    }
    last = index;
  }
}

// Robots turning through +-pi, with schedule events: back to back (broadcasts 3 and 4), a heading change that wraps
// theta_bar by itself (broadcast 6: b from 0.5 to -2.5) and a shape change while headings wrap (broadcast 9).
// `translate`: the robots also drive (else they turn in place, and turningInPlace explains all of the motion).
struct Scenario
{
  std::vector<PlatoonBroadcast> broadcasts;
  std::vector<std::vector<Pose2D>> poses;
};

Scenario turningScenario(const Design& design, bool translate)
{
  PlatoonBroadcastEncoder encoder(design, initialState());
  Scenario scenario;
  for (int k = 0; k < 12; ++k)
  {
    // robot1 turns at +0.6 rad per broadcast through pi, robot2 at -0.5 through -pi (unwrapped headings).
    const double along = translate ? 0.1 * k : 0.0;
    scenario.poses.push_back({{along, translate ? 0.02 * k : 0.0, 2.0 + 0.6 * k}, {along - 1.0, 0.5, -2.2 - 0.5 * k}});
    if (k == 3)
    {
      encoder.queueCommand(1, FormationEvent{"shifted", false, 0.0});
    }
    if (k == 4)
    {
      encoder.queueCommand(2, FormationEvent{"", true, 0.5});
    }
    if (k == 6)
    {
      encoder.queueCommand(3, FormationEvent{"", true, -2.5});
    }
    if (k == 9)
    {
      encoder.queueCommand(4, FormationEvent{"paper", false, 0.0});
    }
    scenario.broadcasts.push_back(encoder.encode(1.0 + kPeriod * k, scenario.poses.back(), nullptr));
  }
  return scenario;
}

TEST(BroadcastProtocol, TheJumpsExplainEveryDiscontinuityOfS)
{
  const Design design = paperDesign();
  const Scenario scenario = turningScenario(design, false);
  ASSERT_EQ(scenario.broadcasts[3].event_id, 1u);
  ASSERT_EQ(scenario.broadcasts[4].event_id, 2u);  // back to back
  ASSERT_EQ(scenario.broadcasts[6].event_id, 3u);
  ASSERT_EQ(scenario.broadcasts[9].event_id, 4u);
  int wraps = 0;
  for (const auto& b : scenario.broadcasts)
  {
    wraps += (b.wrap_theta_bar[0] != 0.0) + (b.wrap_theta_bar[1] != 0.0);
  }
  EXPECT_GE(wraps, 4);
  std::vector<int> every(scenario.broadcasts.size());
  for (std::size_t k = 0; k < every.size(); ++k)
  {
    every[k] = static_cast<int>(k);
  }
  expectJumpsExplainS(design, scenario.broadcasts, scenario.poses, every);
}

TEST(BroadcastProtocol, MissedEventsAndWrapsAreRecoveredFromTheCounters)
{
  const Design design = paperDesign();
  const Scenario scenario = turningScenario(design, false);
  // Missing 3 and 4 (both events back to back), 6 (the wrapping heading change) and single broadcasts with wraps.
  expectJumpsExplainS(design, scenario.broadcasts, scenario.poses, {0, 2, 5, 7, 9, 11});
  expectJumpsExplainS(design, scenario.broadcasts, scenario.poses, {1, 2, 4, 6, 8, 10});
  expectJumpsExplainS(design, scenario.broadcasts, scenario.poses, {0, 11});
}

// The largest change of robot1's observer error z - L S (S on the broadcasts' branches) from one used broadcast to
// the next, over the scenario without broadcast `skip`; with or without the tracker's jumps.
double largestObserverErrorChange(const Design& design, const Scenario& scenario, int skip, bool apply_jumps)
{
  BroadcastTracker tracker(design, kPeriod, kTimeout);
  ObserverController observer(design, 0);
  const Matrix& L = design.observers[0].L;
  double largest = 0.0;
  Vector previous_error;
  for (int k = 0; k < static_cast<int>(scenario.broadcasts.size()); ++k)
  {
    if (k == skip)
    {
      continue;
    }
    const PlatoonBroadcast& b = scenario.broadcasts[k];
    const BroadcastDecision decision = tracker.offer(b, b.stamp);
    EXPECT_EQ(decision.action, Action::USE) << decision.reason;
    if (!decision.initialise && apply_jumps)
    {
      observer.applyStateJump(decision.state_jump);
    }
    if (previous_error.size() > 0)
    {
      const Vector error = observer.observerState() - L * stateOf(b);
      largest = std::max(largest, (error - previous_error).cwiseAbs().maxCoeff());
    }
    observer.step(observerMeasurement(b, 0, b.theta_bar[0]), decision.dt);
    previous_error = observer.observerState() - L * stateOf(b);
  }
  return largest;
}

TEST(BroadcastProtocol, AnObserverFedThroughTheTrackerSeesNoStepAtWrapsAndEvents)
{
  const Design design = paperDesign();
  const Scenario scenario = turningScenario(design, true);
  const double per_radian = design.observers[0].L.cwiseAbs().maxCoeff();
  for (int skip : {-1, 4, 6})
  {
    const double with = largestObserverErrorChange(design, scenario, skip, true);
    const double without = largestObserverErrorChange(design, scenario, skip, false);
    std::cout << "skip " << skip << ": largest change of z - L S with the jumps " << with << ", without " << without
              << " (|L| " << per_radian << ")" << std::endl;
    // With the jumps only the motion of one or two periods moves the error (a fraction of a radian's worth).
    EXPECT_LT(with, 0.5 * without) << "skip " << skip;
    EXPECT_GT(without, 2.0 * per_radian) << "skip " << skip;  // a 2 pi wrap or an event step
  }
}

TEST(BroadcastTracker, InitialisesOnTheFirstBroadcastThenStepsByTheStampDifference)
{
  const Design design = paperDesign();
  BroadcastTracker tracker(design, kPeriod, kTimeout);
  PlatoonBroadcast b = validBroadcast(design, 1);
  BroadcastDecision d = tracker.offer(b, b.stamp);
  ASSERT_EQ(d.action, Action::USE);
  EXPECT_TRUE(d.initialise);
  EXPECT_DOUBLE_EQ(d.dt, kPeriod);
  b.sequence = 2;
  b.stamp += 0.04;
  d = tracker.offer(b, b.stamp);
  ASSERT_EQ(d.action, Action::USE);
  EXPECT_FALSE(d.initialise);
  EXPECT_NEAR(d.dt, 0.04, 1e-12);
  EXPECT_EQ(d.missed, 0u);
  EXPECT_LT(d.state_jump.cwiseAbs().maxCoeff(), 1e-15);
  b.sequence = 5;  // 3 and 4 lost, 0.15 s later: the step is the true stamp difference, not a period
  b.stamp += 0.15;
  d = tracker.offer(b, b.stamp);
  ASSERT_EQ(d.action, Action::USE);
  EXPECT_EQ(d.missed, 2u);
  EXPECT_NEAR(d.dt, 0.15, 1e-12);
  // Received 50 ms late (a delayed link): dt is still the stamp difference, not the time between receptions.
  b.sequence = 6;
  b.stamp += 0.05;
  d = tracker.offer(b, b.stamp + 0.05);
  ASSERT_EQ(d.action, Action::USE);
  EXPECT_NEAR(d.dt, 0.05, 1e-12);
  // A gap just under the timeout is integrated whole; one whose broadcast arrives older than the timeout stops.
  b.sequence = 7;
  b.stamp += kTimeout - 0.01;
  d = tracker.offer(b, b.stamp);
  ASSERT_EQ(d.action, Action::USE);
  EXPECT_NEAR(d.dt, kTimeout - 0.01, 1e-12);
  b.sequence = 8;
  b.stamp += kPeriod;
  d = tracker.offer(b, b.stamp + kTimeout + 0.01);
  EXPECT_EQ(d.action, Action::STOP);
  EXPECT_NE(d.reason.find("stale"), std::string::npos) << d.reason;
}

TEST(BroadcastTracker, IgnoresDuplicatesAndReorderedBroadcasts)
{
  const Design design = paperDesign();
  BroadcastTracker tracker(design, kPeriod, kTimeout);
  const PlatoonBroadcast b1 = validBroadcast(design, 1), b2 = validBroadcast(design, 2), b3 = validBroadcast(design, 3);
  ASSERT_EQ(tracker.offer(b2, b2.stamp).action, Action::USE);
  const BroadcastDecision duplicate = tracker.offer(b2, b2.stamp);
  EXPECT_EQ(duplicate.action, Action::IGNORE);
  EXPECT_NE(duplicate.reason.find("duplicate"), std::string::npos) << duplicate.reason;
  const BroadcastDecision late = tracker.offer(b1, b2.stamp);
  EXPECT_EQ(late.action, Action::IGNORE);
  EXPECT_NE(late.reason.find("older"), std::string::npos) << late.reason;
  EXPECT_TRUE(tracker.running());
  const BroadcastDecision next = tracker.offer(b3, b3.stamp);
  EXPECT_EQ(next.action, Action::USE);
  EXPECT_NEAR(next.dt, b3.stamp - b2.stamp, 1e-12);
  // A newer sequence number with an older stamp cannot be integrated.
  PlatoonBroadcast odd = validBroadcast(design, 4);
  odd.stamp = b3.stamp - 0.01;
  EXPECT_EQ(tracker.offer(odd, b3.stamp).action, Action::IGNORE);
}

TEST(BroadcastTracker, TheSequenceNumberMayWrapPast2To32)
{
  const Design design = paperDesign();
  BroadcastTracker tracker(design, kPeriod, kTimeout);
  PlatoonBroadcast b = validBroadcast(design, std::numeric_limits<uint32_t>::max());
  ASSERT_EQ(tracker.offer(b, b.stamp).action, Action::USE);
  b.sequence = 0;  // max + 1
  b.stamp += kPeriod;
  const BroadcastDecision d = tracker.offer(b, b.stamp);
  EXPECT_EQ(d.action, Action::USE);
  EXPECT_EQ(d.missed, 0u);
  b.sequence = std::numeric_limits<uint32_t>::max();
  EXPECT_EQ(tracker.offer(b, b.stamp + kPeriod).action, Action::IGNORE);
}

// Each way a broadcast can fail to fit the paper design (two robots, two functions) and a word its reason names.
struct Corruption
{
  std::string what;
  std::function<void(PlatoonBroadcast*)> apply;
  std::string reason_names;
};

std::vector<Corruption> corruptions()
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  return {
      {"h one short", [](PlatoonBroadcast* b) { b->h.pop_back(); }, "h has 1 entries"},
      {"h one long", [](PlatoonBroadcast* b) { b->h.push_back(0.0); }, "h has 3 entries"},
      {"theta_bar one short", [](PlatoonBroadcast* b) { b->theta_bar.pop_back(); }, "theta_bar has 1"},
      {"wrap_theta_bar one short", [](PlatoonBroadcast* b) { b->wrap_theta_bar.pop_back(); }, "wrap_theta_bar"},
      {"wrap_turns empty", [](PlatoonBroadcast* b) { b->wrap_turns.clear(); }, "wrap_turns"},
      {"wrap_h one long", [](PlatoonBroadcast* b) { b->wrap_h.push_back(0.0); }, "wrap_h"},
      {"event_jump_h empty", [](PlatoonBroadcast* b) { b->event_jump_h.clear(); }, "event_jump_h"},
      {"event_jump_h_total short", [](PlatoonBroadcast* b) { b->event_jump_h_total.pop_back(); }, "event_jump_h_total"},
      {"robots in another order", [](PlatoonBroadcast* b) { std::swap(b->robots[0], b->robots[1]); }, "another order"},
      {"another robot", [](PlatoonBroadcast* b) { b->robots[1] = "robot7"; }, "robot7"},
      {"a robot missing", [](PlatoonBroadcast* b) { b->robots.pop_back(); }, "robots lists 1"},
      {"unknown shape", [](PlatoonBroadcast* b) { b->shape = "circle"; }, "circle"},
      {"NaN in h", [nan](PlatoonBroadcast* b) { b->h[1] = nan; }, "NaN/Inf value: h[1]"},
      {"Inf in theta_bar", [inf](PlatoonBroadcast* b) { b->theta_bar[0] = -inf; }, "theta_bar[0]"},
      {"NaN in wrap_h", [nan](PlatoonBroadcast* b) { b->wrap_h[0] = nan; }, "wrap_h[0]"},
      {"NaN in event_jump_h_total", [nan](PlatoonBroadcast* b) { b->event_jump_h_total[0] = nan; },
       "event_jump_h_total[0]"},
      {"Inf path heading", [inf](PlatoonBroadcast* b) { b->path_heading = inf; }, "path_heading"},
      {"NaN heading change total", [nan](PlatoonBroadcast* b) { b->event_heading_change_total = nan; },
       "event_heading_change_total"},
      // Track fields on a straight-path design.
      {"on a track", [](PlatoonBroadcast* b) { b->on_track = true; }, "on_track is true but the design has no track"},
      {"a track mode", [](PlatoonBroadcast* b) { b->mode = 1; }, "mode 1 is not in the design (it has 1)"},
      {"track curvatures", [](PlatoonBroadcast* b) { b->track_curvature.assign(2, 0.0); }, "track_curvature has 2"},
      {"NaN curvature", [nan](PlatoonBroadcast* b) { b->curvature = nan; }, "curvature"},
  };
}

TEST(BroadcastTracker, StopsOnEveryMismatchWithTheDesignAndRestartsOnAValidBroadcast)
{
  const Design design = paperDesign();
  uint32_t sequence = 1;
  BroadcastTracker tracker(design, kPeriod, kTimeout);
  for (const Corruption& corruption : corruptions())
  {
    PlatoonBroadcast good = validBroadcast(design, sequence++);
    ASSERT_EQ(tracker.offer(good, good.stamp).action, Action::USE) << corruption.what;
    PlatoonBroadcast bad = validBroadcast(design, sequence++);
    corruption.apply(&bad);
    EXPECT_NE(findBroadcastMismatch(design, bad), "") << corruption.what;
    const BroadcastDecision d = tracker.offer(bad, bad.stamp);
    EXPECT_EQ(d.action, Action::STOP) << corruption.what;
    EXPECT_NE(d.reason.find(corruption.reason_names), std::string::npos) << corruption.what << ": " << d.reason;
    EXPECT_FALSE(tracker.running()) << corruption.what;
    // The same bad broadcast again gives the same words (shown once), and a valid one starts a new run.
    EXPECT_EQ(tracker.offer(bad, bad.stamp).reason, d.reason) << corruption.what;
    PlatoonBroadcast resumed = validBroadcast(design, sequence++);
    const BroadcastDecision r = tracker.offer(resumed, resumed.stamp);
    EXPECT_EQ(r.action, Action::USE) << corruption.what;
    EXPECT_TRUE(r.initialise) << corruption.what;
  }
}

TEST(BroadcastTracker, ThreeRobotsWithTwoThetaBarEntriesAreRefused)
{
  // The case tried by hand: the right number of functions, theta_bar and the wrap arrays one robot short.
  Design design = paperDesign();
  design.robots.push_back("robot3");
  design.platoon_functions.H.conservativeResize(2, 9);
  design.platoon_functions.H.setZero();
  PlatoonBroadcast b;
  b.shape = "paper";
  b.robots = design.robots;
  b.theta_bar = {0.1, 0.2};
  b.wrap_theta_bar = {0.0, 0.0};
  b.wrap_turns = {0, 0};
  b.h = b.wrap_h = b.event_jump_h = b.event_jump_h_total = {0.0, 0.0};
  b.sequence = 1;
  BroadcastTracker tracker(design, kPeriod, kTimeout);
  const BroadcastDecision d = tracker.offer(b, 0.0);
  EXPECT_EQ(d.action, Action::STOP);
  EXPECT_NE(d.reason.find("theta_bar has 2 entries, the design has 3 robots"), std::string::npos) << d.reason;
}

TEST(BroadcastTracker, StopsOnAHaltAStaleBroadcastAndAnEventCounterGoingBack)
{
  const Design design = paperDesign();
  BroadcastTracker tracker(design, kPeriod, kTimeout);
  PlatoonBroadcast b = validBroadcast(design, 1);
  b.halt = true;
  b.halt_reason = "robot2 controller silent";
  BroadcastDecision d = tracker.offer(b, b.stamp);
  EXPECT_EQ(d.action, Action::STOP);
  EXPECT_NE(d.reason.find("robot2 controller silent"), std::string::npos) << d.reason;
  b = validBroadcast(design, 2);
  d = tracker.offer(b, b.stamp + kTimeout + 0.01);
  EXPECT_EQ(d.action, Action::STOP);
  EXPECT_NE(d.reason.find("stale"), std::string::npos) << d.reason;
  EXPECT_EQ(tracker.offer(b, b.stamp + kTimeout - 0.01).action, Action::USE);
  b = validBroadcast(design, 3);
  b.event_id = 5;
  ASSERT_EQ(tracker.offer(b, b.stamp).action, Action::USE);
  b = validBroadcast(design, 4);
  b.event_id = 4;
  d = tracker.offer(b, b.stamp);
  EXPECT_EQ(d.action, Action::STOP);
  EXPECT_NE(d.reason.find("event_id went back"), std::string::npos) << d.reason;
}

TEST(StatusAnnouncer, AStopIsAnnouncedOncePerEpisodeAndRunningEverySecond)
{
  StatusAnnouncer announcer(1.0);
  EXPECT_TRUE(announcer.shouldAnnounce(false, "waiting for the first broadcast", 0.0));
  EXPECT_FALSE(announcer.shouldAnnounce(false, "waiting for the first broadcast", 5.0));
  EXPECT_TRUE(announcer.shouldAnnounce(true, "running", 5.1));
  EXPECT_FALSE(announcer.shouldAnnounce(true, "running", 5.5));
  EXPECT_TRUE(announcer.shouldAnnounce(true, "running", 6.1));  // heartbeat
  EXPECT_TRUE(announcer.shouldAnnounce(false, "broadcast rejected: h has 1 entries", 6.2));
  for (double t = 6.25; t < 20.0; t += 0.05)
  {
    EXPECT_FALSE(announcer.shouldAnnounce(false, "broadcast rejected: h has 1 entries", t));
  }
  EXPECT_TRUE(announcer.shouldAnnounce(false, "broadcast stale: older than the timeout of 0.3 s", 20.0));
  EXPECT_TRUE(announcer.shouldAnnounce(true, "running", 20.1));
  EXPECT_TRUE(announcer.shouldAnnounce(false, "broadcast rejected: h has 1 entries", 20.2));  // a new episode
}

TEST(ParameterRules, SayWhichRuleAValueBreaks)
{
  EXPECT_EQ(positiveNumberRule(0.3), "");
  EXPECT_NE(positiveNumberRule(0.0).find("positive"), std::string::npos);
  EXPECT_NE(positiveNumberRule(-1.0).find("-1"), std::string::npos);
  EXPECT_NE(positiveNumberRule(std::nan("")), "");
  EXPECT_NE(positiveNumberRule(std::numeric_limits<double>::infinity()), "");
  EXPECT_EQ(nonNegativeIntegerRule(0), "");
  EXPECT_NE(nonNegativeIntegerRule(-2), "");
  EXPECT_EQ(choiceRule("tf", {"ground_truth", "tf"}), "");
  EXPECT_EQ(choiceRule("odom", {"ground_truth", "tf"}), "must be 'ground_truth' or 'tf', got 'odom'");
  EXPECT_EQ(choiceRule("x", {"a", "b", "c"}), "must be 'a', 'b' or 'c', got 'x'");
  EXPECT_EQ(nonEmptyRule("map"), "");
  EXPECT_EQ(nonEmptyRule(""), "must not be empty");
}

TEST(ParameterRules, TopicPatternsNeedTheRobotPlaceholder)
{
  EXPECT_EQ(topicPatternRule("{robot}/pose"), "");
  EXPECT_EQ(topicPatternRule("/mocap/{robot}/pose"), "");
  EXPECT_EQ(topicPatternRule("/mocap/pose"), "must contain {robot} (one topic per robot), got '/mocap/pose'");
  EXPECT_EQ(topicPatternRule("{robot}/po se"), "must be a ROS topic name with {robot} in it, got '{robot}/po se'");
  EXPECT_EQ(expandTopicPattern("/vicon/{robot}/{robot}", "amigo2"), "/vicon/amigo2/amigo2");
  EXPECT_EQ(expandTopicPattern("{robot}", "{robot}x"), "{robot}x");  // no re-expansion of what was inserted
}

}  // namespace
}  // namespace formation_control
