// Supervisor: the loss and rejoin rules with an injected clock (README.md, "Supervisor rules").
#include <formation_supervisor/supervisor.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>
#include <string>
#include <vector>

namespace formation_supervisor
{
namespace
{
const std::vector<std::string> TEAM = {"robot1", "robot2", "robot3", "robot4", "robot5"};

std::vector<std::string> without(std::vector<std::string> names, const std::set<std::string>& lost)
{
  std::vector<std::string> kept;
  for (const auto& n : names)
  {
    if (lost.count(n) == 0)
    {
      kept.push_back(n);
    }
  }
  return kept;
}

/// Poses and heartbeats of every robot except `silent`, stamped t.
void feed(Supervisor* s, double t, const std::set<std::string>& silent = {})
{
  for (const auto& robot : TEAM)
  {
    if (silent.count(robot) == 0)
    {
      s->notePose(robot, t);
      s->noteHeartbeat(robot, t);
    }
  }
}

/// Runs from t0 to t1 at `dt` with the robots for which `silent(robot, t)` holds silent, finishing every
/// redesign at once (successfully); returns the number of redesigns started and collects the events.
int run(Supervisor* s, double t0, double t1, double dt, const std::function<bool(const std::string&, double)>& silent,
        std::vector<SupervisorEvent>* events = nullptr)
{
  int redesigns = 0;
  int version = 0;
  const int steps = static_cast<int>((t1 - t0) / dt + 0.5);
  for (int k = 0; k <= steps; ++k)
  {
    const double t = t0 + k * dt;
    std::set<std::string> quiet;
    for (const auto& robot : TEAM)
    {
      if (silent(robot, t))
      {
        quiet.insert(robot);
      }
    }
    feed(s, t, quiet);
    const Decision d = s->update(t);
    if (events)
    {
      events->insert(events->end(), d.events.begin(), d.events.end());
    }
    if (d.redesign)
    {
      ++redesigns;
      s->redesignFinished(true, ++version);
    }
  }
  return redesigns;
}

TEST(Supervisor, StalePoseAt099SecondsIsNotLostAt101SecondsIsLost)
{
  Supervisor s(TEAM, 0.0);
  feed(&s, 0.0);
  for (const auto& robot : TEAM)
  {
    if (robot != "robot3")
    {
      s.notePose(robot, 1.0);
    }
    s.noteHeartbeat(robot, 1.0);
  }
  Decision d = s.update(0.99);
  EXPECT_TRUE(d.events.empty());
  EXPECT_FALSE(d.redesign);
  EXPECT_EQ(d.wanted, TEAM);
  d = s.update(1.0);  // exactly loss_timeout: not yet (strictly older is lost)
  EXPECT_TRUE(d.events.empty());
  d = s.update(1.01);
  ASSERT_EQ(d.events.size(), 1U);
  EXPECT_EQ(d.events[0].kind, EventKind::LOST);
  EXPECT_EQ(d.events[0].robot, "robot3");
  EXPECT_EQ(d.events[0].cause, LossCause::POSE_STALE);
  EXPECT_NE(d.events[0].message.find("robot3 lost: pose stale for 1.01 s"), std::string::npos) << d.events[0].message;
  EXPECT_TRUE(d.redesign);
  EXPECT_EQ(d.redesign_robots, without(TEAM, {"robot3"}));
  EXPECT_TRUE(s.isLost("robot3"));
  EXPECT_EQ(s.lossCause("robot3"), LossCause::POSE_STALE);
}

TEST(Supervisor, HeartbeatAndLinkLosses)
{
  Supervisor s(TEAM, 0.0);
  feed(&s, 0.0);
  for (const auto& robot : TEAM)
  {
    s.notePose(robot, 1.2);
    if (robot != "robot2")
    {
      s.noteHeartbeat(robot, 1.2);
    }
  }
  s.noteLink("robot4", false, 0.5);
  Decision d = s.update(0.99 + 0.0);
  ASSERT_EQ(d.events.size(), 1U);  // the link at once
  EXPECT_EQ(d.events[0].robot, "robot4");
  EXPECT_EQ(d.events[0].cause, LossCause::LINK_LOST);
  EXPECT_NE(d.events[0].message.find("connection lost"), std::string::npos);
  EXPECT_TRUE(d.redesign);
  s.redesignFinished(true, 1);
  d = s.update(1.01);
  ASSERT_EQ(d.events.size(), 1U);
  EXPECT_EQ(d.events[0].robot, "robot2");
  EXPECT_EQ(d.events[0].cause, LossCause::HEARTBEAT_STOPPED);
  EXPECT_EQ(d.redesign_robots, without(TEAM, {"robot2", "robot4"}));
  // Heartbeats ignored when not monitored.
  SupervisorConfig config;
  config.monitor_heartbeat = false;
  Supervisor t(TEAM, 0.0, config);
  for (const auto& robot : TEAM)
  {
    t.notePose(robot, 1.5);
  }
  EXPECT_TRUE(t.update(1.9).events.empty());
}

TEST(Supervisor, RejoinsAfterBeingSeenContinuouslyForRejoinAfter)
{
  Supervisor s(TEAM, 0.0);
  std::vector<SupervisorEvent> events;
  // robot3 is silent on [1, 4), then healthy.
  const auto silent = [](const std::string& robot, double t) { return robot == "robot3" && t >= 1.0 && t < 4.0; };
  EXPECT_EQ(run(&s, 0.0, 5.99, 0.01, silent, &events), 1);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_NEAR(events[0].time, 2.0 - 0.01 + 0.02, 0.011);  // last pose 0.99: lost once older than 1 s
  EXPECT_TRUE(s.isLost("robot3"));                        // seen since 4.0, 1.99 s at 5.99
  events.clear();
  EXPECT_EQ(run(&s, 6.0, 7.0, 0.01, silent, &events), 1);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].kind, EventKind::REJOINED);
  EXPECT_NEAR(events[0].time, 6.0, 1e-9);
  EXPECT_NE(events[0].message.find("seen continuously for 2 s"), std::string::npos) << events[0].message;
  EXPECT_EQ(s.activeRobots(), TEAM);
}

TEST(Supervisor, AGapInTheRevivedRobotsPosesRestartsTheRejoinClock)
{
  Supervisor s(TEAM, 0.0);
  // Silent on [1, 3), alive [3, 4.5), silent [4.5, 5.7) (a gap > 1 s), alive from 5.7: rejoins at 7.7, not 5.0.
  const auto silent = [](const std::string& robot, double t) {
    return robot == "robot3" && ((t >= 1.0 && t < 3.0) || (t >= 4.5 && t < 5.7));
  };
  std::vector<SupervisorEvent> events;
  run(&s, 0.0, 9.0, 0.01, silent, &events);
  ASSERT_EQ(events.size(), 2U);
  EXPECT_EQ(events[1].kind, EventKind::REJOINED);
  EXPECT_NEAR(events[1].time, 7.7, 0.011);
}

TEST(Supervisor, FlappingWithinOneSecondGivesAtMostOneRedesign)
{
  // Failures shorter than loss_timeout are never losses: 0.8 s silent, 0.4 s alive, over 20 s.
  {
    Supervisor s(TEAM, 0.0);
    const auto silent = [](const std::string& robot, double t) {
      return robot == "robot3" && t >= 1.0 && std::fmod(t - 1.0, 1.2) < 0.8;
    };
    EXPECT_EQ(run(&s, 0.0, 20.0, 0.01, silent), 0);
  }
  // Longer failures, each revival shorter than rejoin_after: lost once, never back while it flaps.
  {
    Supervisor s(TEAM, 0.0);
    const auto silent = [](const std::string& robot, double t) {
      return robot == "robot3" && t >= 1.0 && t < 21.0 && std::fmod(t - 1.0, 2.0) < 1.2;
    };
    std::vector<SupervisorEvent> events;
    EXPECT_EQ(run(&s, 0.0, 21.0, 0.01, silent, &events), 1);
    EXPECT_EQ(events.size(), 1U);
    // When it stops flapping it rejoins once, rejoin_after after its last revival (20.2 + 2).
    events.clear();
    EXPECT_EQ(run(&s, 21.01, 25.0, 0.01, silent, &events), 1);
    ASSERT_EQ(events.size(), 1U);
    EXPECT_NEAR(events[0].time, 22.2, 0.011);
  }
  // A driver link that fails and recovers every 0.5 s: one loss, no rejoin while it flaps.
  {
    Supervisor s(TEAM, 0.0);
    int redesigns = 0;
    for (int k = 0; k <= 2000; ++k)
    {
      const double t = 0.01 * k;
      feed(&s, t);
      if (t >= 1.0 && k % 50 == 0)
      {
        s.noteLink("robot5", (k / 50) % 2 == 0, t);
      }
      const Decision d = s.update(t);
      if (d.redesign)
      {
        ++redesigns;
        s.redesignFinished(true, redesigns);
      }
    }
    EXPECT_EQ(redesigns, 1);
    EXPECT_TRUE(s.isLost("robot5"));
  }
}

TEST(Supervisor, ManualRemoveAndAdd)
{
  Supervisor s(TEAM, 0.0);
  std::string error;
  EXPECT_FALSE(s.requestRemove("robot9", &error));
  EXPECT_EQ(error, "unknown robot 'robot9'");
  EXPECT_FALSE(s.requestAdd("robot9", &error));
  feed(&s, 0.0);
  ASSERT_TRUE(s.requestRemove("robot2"));
  Decision d = s.update(0.1);
  ASSERT_EQ(d.events.size(), 1U);
  EXPECT_EQ(d.events[0].cause, LossCause::REMOVED_BY_HAND);
  EXPECT_EQ(d.events[0].message, "robot2 lost: removed by hand");
  EXPECT_EQ(d.redesign_robots, without(TEAM, {"robot2"}));
  s.redesignFinished(true, 1);
  // Healthy but removed: stays out.
  const auto none = [](const std::string&, double) { return false; };
  EXPECT_EQ(run(&s, 0.2, 10.0, 0.1, none), 0);
  EXPECT_TRUE(s.isLost("robot2"));
  // Added back while healthy: rejoins at the next update, without the hysteresis.
  ASSERT_TRUE(s.requestAdd("robot2"));
  feed(&s, 10.1);
  d = s.update(10.1);
  ASSERT_EQ(d.events.size(), 1U);
  EXPECT_EQ(d.events[0].kind, EventKind::REJOINED);
  EXPECT_EQ(d.events[0].message, "robot2 rejoined: added by hand");
  EXPECT_TRUE(d.redesign);
  EXPECT_EQ(d.redesign_robots, TEAM);
  // Added back while silent: rejoins by the normal rule once seen for rejoin_after.
  s.redesignFinished(true, 2);
  s.requestRemove("robot4");
  s.update(10.2);
  s.redesignFinished(true, 3);
  const auto silent4 = [](const std::string& robot, double t) { return robot == "robot4" && t < 12.0; };
  std::vector<SupervisorEvent> events;
  run(&s, 10.3, 11.5, 0.1, silent4, &events);
  EXPECT_TRUE(events.empty());
  s.requestAdd("robot4");  // its pose is 1.4 s old: not healthy, so no rejoin at once
  run(&s, 11.6, 15.0, 0.1, silent4, &events);
  ASSERT_EQ(events.size(), 1U);
  EXPECT_EQ(events[0].kind, EventKind::REJOINED);
  EXPECT_NEAR(events[0].time, 14.0, 1e-6);
}

TEST(Supervisor, ChangesDuringARedesignAreMergedIntoTheNextOne)
{
  Supervisor s(TEAM, 0.0);
  feed(&s, 0.0);
  s.requestRemove("robot3");
  Decision d = s.update(0.1);
  ASSERT_TRUE(d.redesign);
  EXPECT_EQ(d.redesign_robots, without(TEAM, {"robot3"}));
  // Two more robots lost while it runs: no second redesign in flight.
  s.requestRemove("robot4");
  d = s.update(0.2);
  EXPECT_FALSE(d.redesign);
  EXPECT_TRUE(d.in_flight);
  EXPECT_TRUE(d.pending);
  s.requestRemove("robot1");
  d = s.update(0.3);
  EXPECT_FALSE(d.redesign);
  EXPECT_EQ(d.active, TEAM);  // the old design is in force until the new one is
  s.redesignFinished(true, 1);
  d = s.update(0.4);
  ASSERT_TRUE(d.redesign);
  EXPECT_EQ(d.redesign_robots, (std::vector<std::string>{"robot2", "robot5"}));
  EXPECT_EQ(d.active, without(TEAM, {"robot3"}));
  EXPECT_EQ(d.active_version, 1);
  // A loss and a return while a redesign runs cancel out: nothing more to do afterwards.
  s.requestRemove("robot2");
  d = s.update(0.5);
  EXPECT_TRUE(d.pending);
  s.requestAdd("robot2");
  d = s.update(0.6);
  EXPECT_FALSE(d.pending);
  s.redesignFinished(true, 2);
  d = s.update(0.7);
  EXPECT_FALSE(d.redesign);
  EXPECT_EQ(d.active, (std::vector<std::string>{"robot2", "robot5"}));
}

TEST(Supervisor, AFailedRedesignIsNotRetriedUntilTheWantedSetChanges)
{
  Supervisor s(TEAM, 0.0);
  feed(&s, 0.0);
  s.requestRemove("robot3");
  ASSERT_TRUE(s.update(0.1).redesign);
  s.redesignFinished(false, 0);
  Decision d = s.update(0.2);
  EXPECT_FALSE(d.redesign);
  EXPECT_EQ(d.active, TEAM);
  s.requestRemove("robot4");
  d = s.update(0.3);
  ASSERT_TRUE(d.redesign);
  EXPECT_EQ(d.redesign_robots, without(TEAM, {"robot3", "robot4"}));
}

TEST(Supervisor, EveryRobotLostHaltsWithoutARedesign)
{
  Supervisor s(TEAM, 0.0);
  for (const auto& robot : TEAM)
  {
    s.requestRemove(robot);
  }
  const Decision d = s.update(0.1);
  EXPECT_EQ(d.events.size(), TEAM.size());
  EXPECT_TRUE(d.halt);
  EXPECT_FALSE(d.redesign);
  EXPECT_TRUE(d.wanted.empty());
  // A robot never heard of is lost loss_timeout after the start.
  Supervisor t(TEAM, 10.0);
  EXPECT_TRUE(t.update(11.0).events.empty());
  EXPECT_EQ(t.update(11.01).events.size(), TEAM.size());
}

TEST(Supervisor, ObservationsAreAppliedBeforeTheDecision)
{
  Supervisor s(TEAM, 0.0);
  Observations o;
  for (const auto& robot : TEAM)
  {
    o.poses.push_back({robot, 0.5});
    o.heartbeats.push_back({robot, 0.5});
  }
  o.links.push_back({"robot1", false, 0.5});
  o.remove_requests.push_back("robot2");
  const Decision d = s.update(0.6, o);
  EXPECT_EQ(d.events.size(), 2U);
  EXPECT_EQ(d.redesign_robots, without(TEAM, {"robot1", "robot2"}));
}

TEST(Supervisor, RefusesBadConfiguration)
{
  EXPECT_THROW(Supervisor({}, 0.0), std::invalid_argument);
  EXPECT_THROW(Supervisor({"a", "a"}, 0.0), std::invalid_argument);
  SupervisorConfig config;
  config.loss_timeout = 0.0;
  EXPECT_THROW(Supervisor({"a"}, 0.0, config), std::invalid_argument);
}

}  // namespace
}  // namespace formation_supervisor
