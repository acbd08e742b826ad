// System checker of the drop-out rostests (test/formation_dropout.test at the workspace root; docs/dropout.md):
// it drives the disturbances itself at the given sim times (fail a robot in the simulator, stall or remove; revive
// it; kill its controller node; remove or add it by hand through the supervisor) and judges from ground truth:
//  - after every disturbance and schedule event, the formation error of the robots that should be
//    active (max |h|, |theta_bar| of the active design on their ground truth) is below `tolerance` from settle_time
//    after it until the next one, and the broadcast's robots are those robots;
//  - no collision (the simulator's count) and no two robots closer than min_distance at any ground-truth sample (a
//    stalled robot counts at the place it stopped);
//  - every new design active on every robot it names (observer_state running with its version, by the stamp of
//    the broadcast it stepped on) within max_switch_latency (1 s of sim time) of its detection, and no broadcast
//    gap longer than max_halt;
//  - the number of designs published, when expected_designs >= 0 (a short drop-out must cause none).
// Broadcasts are judged once the ground truth of their time has arrived (a loaded machine delivers both late).
#include "../../../formation_control/test/sim_clock.h"

#include <amigobot_sim/FailRobot.h>
#include <amigobot_sim/ReviveRobot.h>
#include <formation_control/DesignUpdate.h>
#include <formation_control/ObserverState.h>
#include <formation_control/PlatoonState.h>
#include <formation_control/platoon_functions.h>
#include <formation_control/ros/common.h>
#include <formation_control/ros/sync_port.h>
#include <formation_supervisor/ChangeRobot.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/UInt32.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

namespace formation_supervisor
{
namespace
{
using formation_control::Design;
using formation_control::Pose2D;

struct Action
{
  double t = 0.0;
  std::string kind;  ///< fail | revive | kill | remove | add
  std::string robot;
  std::string mode;                 ///< fail: stall | remove
  std::vector<std::string> expect;  ///< the robots active from settle_time after it (empty: unchanged)
  double settle = -1.0;             ///< [s] its own settle time (< 0: the case's)
};

struct Window  ///< from a disturbance or schedule event to the next
{
  Window(double start_time, std::string cause, std::vector<std::string> expected, double settle_time)
    : start(start_time), why(std::move(cause)), expect(std::move(expected)), settle(settle_time)
  {}
  double start = 0.0;
  std::string why;
  std::vector<std::string> expect;
  double settle = 0.0;     ///< [s] judged from start + settle
  double max_error = 0.0;  ///< after start + settle
  int samples = 0;
  int wrong_robots = 0;  ///< settled broadcasts whose robots were not `expect`
  double last_violation = -1.0;
  std::string worst;
};

std::string joined(const std::vector<std::string>& names)
{
  std::ostringstream out;
  for (std::size_t i = 0; i < names.size(); ++i)
  {
    out << (i ? ", " : "") << names[i];
  }
  return out.str();
}

class DropoutChecker : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ros::NodeHandle pnh("~");
    designs_[0] = std::make_shared<Design>(formation_control::loadDesignParameter(pnh));
    team_ = designs_[0]->robots;
    // The case's own parameters (test/dropout_cases.yaml, loaded under ~cases), then ~ for the rest.
    std::string name;
    pnh.param("case", name, std::string());
    ros::NodeHandle cnh(pnh, "cases/" + name);
    ASSERT_TRUE(cnh.hasParam("actions")) << "no case '" << name << "' in ~cases (test/dropout_cases.yaml)";
    cnh.param("duration", duration_, designs_[0]->scenario.duration);
    // Schedule events settle within the scenario's settle_time; a disturbance within the case's (default the same).
    settle_time_ = designs_[0]->scenario.settle_time;
    cnh.param("settle_time", disturbance_settle_time_, settle_time_);
    cnh.param("tolerance", tolerance_, 0.05);
    cnh.param("min_distance", min_distance_, 2.0 * formation_design::AMIGOBOT_RADIUS);
    // [s] of sim time: at 10x real time 1 s is 0.1 s of wall time for the update to reach every controller process
    // (a loaded CI machine took 0.65 s of sim time once, with each controller its own process).
    cnh.param("max_switch_latency", max_switch_latency_, 1.0);
    cnh.param("max_halt", max_halt_, 2.0);
    cnh.param("expected_designs", expected_designs_, -1);
    readActions(cnh);
    // Sync mode: this checker is in the loop (the simulator waits for its answer every period), so that each
    // action happens exactly at its time: at the period that ends there, before the simulator steps on.
    formation_control::ParameterReader params(pnh);
    sync_ = std::make_unique<formation_control::SyncPort>(params, pnh);
    params.throwIfAnyProblem();
    const std::size_t n = team_.size();
    histories_.resize(n);
    removed_.assign(n, false);
    for (std::size_t i = 0; i < n; ++i)
    {
      subs_.push_back(nh_.subscribe<nav_msgs::Odometry>(team_[i] + "/ground_truth", QUEUE,
                                                        [this, i](const nav_msgs::Odometry::ConstPtr& m) {
                                                          std::lock_guard<std::mutex> lock(mutex_);
                                                          onTruth(i, m);
                                                        }));
      subs_.push_back(nh_.subscribe<formation_control::ObserverState>(
          team_[i] + "/observer_state", QUEUE, [this, i](const formation_control::ObserverState::ConstPtr& m) {
            std::lock_guard<std::mutex> lock(mutex_);
            const auto key = std::make_pair(m->design_version, team_[i]);
            if (m->running && !first_running_.count(key))
            {
              // The stamp of the broadcast the controller stepped on, not this checker's receipt (which lags on a
              // loaded machine).
              first_running_[key] = m->header.stamp.isZero() ? ros::Time::now().toSec() : m->header.stamp.toSec();
            }
          }));
    }
    for (std::size_t i = 0; i < n; ++i)
    {
      // The simulator starts once its listeners (this checker among them) subscribe to every cmd_vel too.
      subs_.push_back(
          nh_.subscribe<geometry_msgs::Twist>(team_[i] + "/cmd_vel", 20, [this](const geometry_msgs::Twist::ConstPtr&) {
            std::lock_guard<std::mutex> lock(mutex_);
            ++commands_;
          }));
    }
    subs_.push_back(nh_.subscribe("/platoon/design", 5, &DropoutChecker::onDesign, this));
    subs_.push_back(nh_.subscribe("/platoon/state", QUEUE, &DropoutChecker::onPlatoon, this));
    subs_.push_back(
        nh_.subscribe<std_msgs::UInt32>("/amigobot_sim/collisions", 1, [this](const std_msgs::UInt32::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          collisions_ = m->data;
        }));
    windows_.emplace_back(0.0, "start", team_, settle_time_);
    if (sync_->enabled())
    {
      // Last: its answers come on the spinner's threads and perform actions on what is set up above.
      sync_->addProducer(sync_->simulatorTopic());
      sync_->start(nh_, "", [this] { onSyncChange(); });
    }
  }

  void TearDown() override
  {
    if (sync_)
    {
      sync_->shutdown();  // first: its callbacks act on this fixture (the spinner outlives it)
    }
    for (auto& subscriber : subs_)
    {
      subscriber.shutdown();
    }
  }

  void readActions(ros::NodeHandle& pnh)
  {
    XmlRpc::XmlRpcValue list;
    if (!pnh.getParam("actions", list))
    {
      return;
    }
    ASSERT_EQ(list.getType(), XmlRpc::XmlRpcValue::TypeArray) << "~actions must be a list";
    for (int k = 0; k < list.size(); ++k)
    {
      XmlRpc::XmlRpcValue& item = list[k];
      ASSERT_EQ(item.getType(), XmlRpc::XmlRpcValue::TypeStruct) << "~actions[" << k << "] must be a map";
      Action a;
      a.t = item["t"].getType() == XmlRpc::XmlRpcValue::TypeInt ? static_cast<int>(item["t"]) :
                                                                  static_cast<double>(item["t"]);
      a.kind = static_cast<std::string>(item["action"]);
      a.robot = static_cast<std::string>(item["robot"]);
      if (item.hasMember("mode"))
      {
        a.mode = static_cast<std::string>(item["mode"]);
      }
      if (item.hasMember("settle"))
      {
        a.settle = item["settle"].getType() == XmlRpc::XmlRpcValue::TypeInt ? static_cast<int>(item["settle"]) :
                                                                              static_cast<double>(item["settle"]);
      }
      if (item.hasMember("expect"))
      {
        for (int j = 0; j < item["expect"].size(); ++j)
        {
          a.expect.push_back(static_cast<std::string>(item["expect"][j]));
        }
      }
      actions_.push_back(a);
    }
  }

  void onDesign(const formation_control::DesignUpdate::ConstPtr& m)
  {
    auto design = std::make_shared<Design>();
    std::string error;
    const bool ok = formation_control::parseDesign(m->design_yaml, design.get(), &error);
    std::lock_guard<std::mutex> lock(mutex_);
    EXPECT_TRUE(ok) << "design version " << m->version << ": " << error;
    if (!ok || designs_.count(m->version))
    {
      return;
    }
    designs_[m->version] = design;
    updates_.push_back(*m);
    std::cout << "design version " << m->version << " at t = " << m->header.stamp.toSec() << " s for ["
              << joined(m->robots) << "] (" << m->reason << "), designed in " << m->design_seconds << " s" << std::endl;
  }

  /// Robot i's ground truth nearest to time t (false: none within 0.1 s, e.g. a stalled robot's silent topic).
  bool poseAt(std::size_t i, double t, Pose2D* pose) const
  {
    const auto& h = histories_[i];
    double best = std::numeric_limits<double>::infinity();
    for (const auto& sample : h)
    {
      if (std::abs(sample.first - t) < best)
      {
        best = std::abs(sample.first - t);
        *pose = sample.second;
      }
    }
    return best <= 0.1;
  }

  int teamIndex(const std::string& robot) const
  {
    return static_cast<int>(std::find(team_.begin(), team_.end(), robot) - team_.begin());
  }

  /// A ground-truth pose: kept (the last HISTORY seconds), the distances to the others' latest poses checked, and
  /// the broadcasts waiting for it judged.
  void onTruth(std::size_t i, const nav_msgs::Odometry::ConstPtr& m)
  {
    const double t = m->header.stamp.toSec();
    const auto& q = m->pose.pose.orientation;
    auto& h = histories_[i];
    h.push_back(
        {t, Pose2D{m->pose.pose.position.x, m->pose.pose.position.y, formation_control::yawOf(q.x, q.y, q.z, q.w)}});
    while (!h.empty() && h.front().first < t - HISTORY)
    {
      h.pop_front();
    }
    latest_truth_ = std::max(latest_truth_, t);
    for (std::size_t j = 0; j < team_.size(); ++j)
    {
      if (j != i && !removed_[i] && !removed_[j] && !histories_[j].empty())
      {
        const Pose2D& a = h.back().second;
        const Pose2D& b = histories_[j].back().second;
        const double d = std::hypot(a.x - b.x, a.y - b.y);
        if (d < min_distance_seen_)
        {
          min_distance_seen_ = d;
          closest_ = team_[std::min(i, j)] + " and " + team_[std::max(i, j)] + " at t = " + std::to_string(t) + " s";
        }
      }
    }
    judgePending();
  }

  /// Broadcasts are judged in order once every robot they name has ground truth up to their time (or, for a robot
  /// whose topic fell silent, a second later): on a loaded machine the poses and the broadcasts arrive late and
  /// in any order, and judging on arrival would skip them.
  void onPlatoon(const formation_control::PlatoonState::ConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back(m);
    judgePending();
  }

  void judgePending()
  {
    while (!pending_.empty())
    {
      const formation_control::PlatoonState::ConstPtr m = pending_.front();
      const double t = m->header.stamp.toSec();
      bool ready = latest_truth_ > t + 1.0;
      if (!ready)
      {
        ready = true;
        for (const std::string& robot : m->robots)
        {
          const auto& h = histories_[static_cast<std::size_t>(teamIndex(robot))];
          ready = ready && !h.empty() && h.back().first >= t;
        }
      }
      if (!ready)
      {
        return;
      }
      pending_.pop_front();
      judge(m);
    }
  }

  /// The window a time belongs to: the latest disturbance or event that began at or before it.
  Window& windowAt(double t)
  {
    Window* found = &windows_.front();
    for (Window& w : windows_)
    {
      if (w.start <= t && w.start >= found->start)
      {
        found = &w;
      }
    }
    return *found;
  }

  void judge(const formation_control::PlatoonState::ConstPtr& m)
  {
    const double t = m->header.stamp.toSec();
    ++broadcasts_;
    if (last_broadcast_ >= 0.0 && t - last_broadcast_ > longest_gap_)
    {
      longest_gap_ = t - last_broadcast_;
      longest_gap_at_ = last_broadcast_;
    }
    last_broadcast_ = t;
    // A schedule event restarts the settling clock; a design switch does not (the disturbance that caused it did).
    if (m->event_id != event_id_)
    {
      std::vector<std::string> expect = windowAt(m->event_stamp.toSec()).expect;  // copied: emplace_back reallocates
      windows_.emplace_back(m->event_stamp.toSec(),
                            "schedule event " + std::to_string(m->event_id) + " (shape " + m->shape + ")", expect,
                            settle_time_);
      event_id_ = m->event_id;
    }
    const auto design = designs_.find(m->design_version);
    if (design == designs_.end())
    {
      // Its DesignUpdate comes on another connection and may arrive later; it must arrive (checked at the end).
      unknown_versions_.insert(m->design_version);
      return;
    }
    // Every robot present in the world: the active ones at the broadcast's time, a stalled one where it stopped.
    std::vector<Pose2D> active;
    for (const std::string& robot : m->robots)
    {
      Pose2D pose;
      if (!poseAt(static_cast<std::size_t>(teamIndex(robot)), t, &pose))
      {
        ++unjudged_;  // a robot whose topic fell silent (stalled) before the broadcaster noticed
        return;
      }
      active.push_back(pose);
    }
    formation_control::FormationState frame =
        formation_control::initialFormationState(*design->second, m->shape, 0.0, 0.0);
    frame.shape = m->shape;
    frame.segment = formation_control::PathSegment{m->path_heading, m->path_point.x, m->path_point.y};
    const formation_control::PlatoonEvaluation eval =
        formation_control::evaluateFormation(*design->second, &frame, active);
    const double error = std::max(eval.h.cwiseAbs().maxCoeff(), eval.theta_bar.cwiseAbs().maxCoeff());
    Window& w = windowAt(t);
    if (error >= tolerance_)
    {
      w.last_violation = t;
    }
    if (t >= w.start + w.settle)
    {
      if (m->robots != w.expect)
      {
        ++w.wrong_robots;
      }
      if (error > w.max_error)
      {
        std::ostringstream where;
        where << "t = " << t << " s, robots [" << joined(m->robots) << "] at";
        for (const Pose2D& p : active)
        {
          where << " (" << p.x << ", " << p.y << ", " << p.theta << ")";
        }
        where << ", h = [" << eval.h.transpose() << "], theta_bar = [" << eval.theta_bar.transpose() << "]";
        w.worst = where.str();
      }
      w.max_error = std::max(w.max_error, error);
      ++w.samples;
    }
  }

  /// Sync mode: the actions due by t_k, then the answer for period k.
  void onSyncChange()
  {
    while (sync_->ready())
    {
      const double t = sync_->stamp().toSec();
      while (next_action_ < actions_.size() && actions_[next_action_].t <= t + 1e-9)
      {
        perform(actions_[next_action_++], t);
      }
      sync_->answer();
    }
  }

  /// Carries out one action at its time `now` [s]; a disturbance opens a window (its expectation holds settle_time
  /// later).
  void perform(const Action& a, double now)
  {
    std::string outcome;
    bool ok = false;
    if (a.kind == "fail" || a.kind == "revive")
    {
      if (a.kind == "fail")
      {
        amigobot_sim::FailRobot call;
        call.request.robot = a.robot;
        call.request.mode = a.mode.empty() ? "stall" : a.mode;
        ok = ros::service::call("/amigobot_sim/fail_robot", call) && call.response.success;
        outcome = call.response.message;
      }
      else
      {
        amigobot_sim::ReviveRobot call;
        call.request.robot = a.robot;
        ok = ros::service::call("/amigobot_sim/revive_robot", call) && call.response.success;
        outcome = call.response.message;
      }
    }
    else if (a.kind == "kill")
    {
      ok = formation_control::killNode("/" + a.robot + "/observer_controller");
    }
    else if (a.kind == "remove" || a.kind == "add")
    {
      ChangeRobot call;
      call.request.robot = a.robot;
      ok = ros::service::call("/formation_supervisor/" + a.kind + "_robot", call) && call.response.success;
      outcome = call.response.message;
    }
    ASSERT_TRUE(ok) << a.kind << " " << a.robot << " failed: " << outcome;
    std::lock_guard<std::mutex> lock(mutex_);
    const int i = teamIndex(a.robot);
    if (a.kind == "fail")
    {
      removed_[i] = a.mode == "remove";
    }
    else if (a.kind == "revive")
    {
      removed_[i] = false;
    }
    const double t = now;
    std::vector<std::string> expect = a.expect.empty() ? windowAt(t).expect : a.expect;
    windows_.emplace_back(t, a.kind + " " + a.robot + (a.mode.empty() ? "" : " (" + a.mode + ")"), expect,
                          a.settle >= 0.0 ? a.settle : disturbance_settle_time_);
    performed_.push_back({t, a.kind + " " + a.robot});
    std::cout << "t = " << t << " s: " << a.kind << " " << a.robot << " " << a.mode << " " << outcome << std::endl;
  }

  ros::NodeHandle nh_;
  std::vector<ros::Subscriber> subs_;
  std::mutex mutex_;
  std::map<uint32_t, std::shared_ptr<Design>> designs_;
  std::vector<formation_control::DesignUpdate> updates_;
  std::vector<std::string> team_;
  std::vector<Action> actions_;
  std::size_t next_action_ = 0;  ///< sync mode: the next action to perform
  std::unique_ptr<formation_control::SyncPort> sync_;
  std::vector<std::pair<double, std::string>> performed_;
  static constexpr uint32_t QUEUE = 2000;  ///< messages per subscription: none dropped while the checker lags
  static constexpr double HISTORY = 10.0;  ///< [s] of ground truth kept per robot
  std::vector<std::deque<std::pair<double, Pose2D>>> histories_;
  std::deque<formation_control::PlatoonState::ConstPtr> pending_;  ///< broadcasts waiting for their ground truth
  double latest_truth_ = -1.0;                                     ///< [s] newest ground-truth stamp of any robot
  long broadcasts_ = 0, unjudged_ = 0;
  std::vector<bool> removed_;
  std::map<std::pair<uint32_t, std::string>, double> first_running_;
  std::vector<Window> windows_;
  double duration_ = 0.0, settle_time_ = 0.0, disturbance_settle_time_ = 0.0, tolerance_ = 0.05, min_distance_ = 0.36;
  double max_switch_latency_ = 1.0, max_halt_ = 2.0;
  int expected_designs_ = -1;
  long commands_ = 0;
  std::set<uint32_t> unknown_versions_;  ///< carried by a broadcast before their DesignUpdate arrived
  uint32_t event_id_ = 0, collisions_ = 0;
  double last_broadcast_ = -1.0, longest_gap_ = 0.0, longest_gap_at_ = 0.0;
  double min_distance_seen_ = std::numeric_limits<double>::infinity();
  std::string closest_;
};

TEST_F(DropoutChecker, RobotsLostAndRejoined)
{
  for (const Action& action : actions_)
  {
    if (sync_->enabled())
    {
      break;  // performed at their periods (onSyncChange)
    }
    ASSERT_TRUE(formation_control::runUntilSimTime(action.t)) << "the simulated clock stopped";
    perform(action, ros::Time::now().toSec());
  }
  ASSERT_TRUE(formation_control::runUntilSimTime(duration_)) << "the simulated clock stopped";
  // Flat out the clock runs ahead of what this checker has judged: let the broadcasts of the run catch up.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(15.0);
  while (ros::ok() && ros::WallTime::now() < give_up)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (last_broadcast_ >= duration_ - 0.1 && pending_.empty())
      {
        break;
      }
    }
    ros::WallDuration(0.01).sleep();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  std::sort(windows_.begin(), windows_.end(), [](const Window& a, const Window& b) { return a.start < b.start; });
  std::cout << "drop-out run: " << team_.size() << " robots, tolerance " << tolerance_ << ", settle_time "
            << settle_time_ << " s after a schedule event, " << disturbance_settle_time_ << " s after a disturbance, "
            << updates_.size() << " designs; " << broadcasts_ << " broadcasts judged, " << unjudged_
            << " without ground truth of a robot they name, " << pending_.size() << " still waiting at the end"
            << std::endl;
  for (std::size_t k = 0; k < windows_.size(); ++k)
  {
    const Window& w = windows_[k];
    const double end = k + 1 < windows_.size() ? windows_[k + 1].start : duration_;
    std::cout << "  from t = " << w.start << " s (" << w.why << "), expecting [" << joined(w.expect)
              << "]: last above tolerance at " << w.last_violation << " s, max error " << w.settle << " s after it "
              << w.max_error << " (" << w.samples << " samples" << (w.worst.empty() ? "" : ", worst at " + w.worst)
              << ")" << std::endl;
    EXPECT_LT(w.max_error, tolerance_) << "from t = " << w.start << " s (" << w.why << ")";
    EXPECT_EQ(w.wrong_robots, 0) << "from t = " << w.start << " s (" << w.why << "): broadcasts for other robots than ["
                                 << joined(w.expect) << "] after settle_time";
    // The windows that last at least settle_time must have been judged (others are too short to settle).
    if (end - w.start > w.settle + 1.0)
    {
      EXPECT_GT(w.samples, 0) << "from t = " << w.start << " s (" << w.why << "): nothing judged";
    }
  }
  for (const auto& update : updates_)
  {
    double active_on_all = -1.0;
    bool all = true;
    for (const std::string& robot : update.robots)
    {
      const auto it = first_running_.find({update.version, robot});
      if (it == first_running_.end())
      {
        all = false;
        continue;
      }
      active_on_all = std::max(active_on_all, it->second);
    }
    const double latency = active_on_all - update.detected.toSec();
    std::cout << "  design version " << update.version << ": detected at " << update.detected.toSec()
              << " s, designed in " << update.design_seconds << " s, active on every robot "
              << (all ? std::to_string(latency) + " s after the detection" : std::string("never")) << std::endl;
    EXPECT_TRUE(all) << "design version " << update.version << " never ran on every robot of it";
    if (all)
    {
      EXPECT_LT(latency, max_switch_latency_) << "design version " << update.version;
    }
  }
  std::cout << "  longest broadcast gap " << longest_gap_ << " s (from t = " << longest_gap_at_
            << " s); min centre distance " << min_distance_seen_ << " m (" << closest_ << "), collisions "
            << collisions_ << std::endl;
  EXPECT_LT(longest_gap_, max_halt_) << "the robots were held longer than detection and redesign take";
  EXPECT_GT(min_distance_seen_, min_distance_);
  EXPECT_EQ(collisions_, 0u);
  EXPECT_GT(commands_, 0);
  for (const uint32_t version : unknown_versions_)
  {
    EXPECT_TRUE(designs_.count(version)) << "broadcasts carried design version " << version << ", never published";
  }
  if (expected_designs_ >= 0)
  {
    EXPECT_EQ(static_cast<int>(updates_.size()), expected_designs_);
  }
}

}  // namespace
}  // namespace formation_supervisor

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "dropout_checker");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
