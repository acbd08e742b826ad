// System checker for the formation rostests in the workspace's test/ directory.
// Everything is judged from the simulator's ground truth, not from the broadcast: after each schedule event the
// platoon functions h and the heading errors theta_bar, evaluated on ground-truth poses with the active shape and
// path segment, must fall below `tolerance` within `settle_time` and stay there; no collision; every command
// within the limits, robots never overlapping. The simulator starts paused (launch/sim_formation.launch): the run
// starts at t = 0 with every node listening, so the first broadcast and every controller's first command must come
// right after t = 0. Modes (~check): formation | stale (cuts the broadcast for a while) | kill (kills one
// controller node) | outage (a link emulator's outage of the broadcast, stale_at s after its first message for
// stale_for s: every robot commanded to zero within 0.5 s, and the formation below tolerance again recovery_time
// after it). ~settle_time_factor scales the settle time (a lossy link's tests allow 1.5 of it). On the wall clock
// (a stand-in fleet of emulators, nothing paused) the run's t = 0 is the first broadcast, and the ground truth is
// whatever publishes <robot>/ground_truth (the emulators' state bridge).
#include "../sim_clock.h"
#include "formation_control/ObserverState.h"
#include "formation_control/PlatoonState.h"
#include "formation_control/platoon_functions.h"
#include "formation_control/ros/common.h"
#include "formation_control/ros/sync_port.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <std_msgs/UInt32.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <iomanip>
#include <limits>
#include <mutex>
#include <sstream>

namespace formation_control
{
namespace
{
struct Window  // one schedule event and the time until the next
{
  double start = 0.0;              ///< [s] sim time of the broadcast that applied the event
  double last_violation = -1.0;    ///< [s] last sample above tolerance (any time in the window)
  double max_error_settled = 0.0;  ///< after start + settle_time
  int settled_samples = 0;
  std::string shape;
  std::string worst;  ///< where the largest settled error was seen
};

class FormationChecker : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ros::NodeHandle pnh("~");
    design_ = loadDesignParameter(pnh);
    frame_ = initialFormationState(design_, design_.shapes.front().name, 0.0, 0.0);
    pnh.param("check", check_, std::string("formation"));
    pnh.param("duration", duration_, 0.0);
    pnh.param("settle_time", settle_time_, 0.0);
    duration_ = duration_ > 0.0 ? duration_ : design_.scenario.duration;  // 0: the scenario's
    settle_time_ = settle_time_ > 0.0 ? settle_time_ : design_.scenario.settle_time;
    // A lossy link may slow the convergence: its tests allow a multiple of the settle time.
    double settle_time_factor = 1.0;
    pnh.param("settle_time_factor", settle_time_factor, 1.0);
    settle_time_ *= settle_time_factor;
    pnh.param("recovery_time", recovery_time_, settle_time_);
    pnh.param("tolerance", tolerance_, 0.05);
    pnh.param("min_distance", min_distance_, 0.0);
    pnh.param("wall_clearance", wall_clearance_, 0.05);
    // Centres closer than one diameter means the simulated AmigoBots overlap.
    min_distance_ = std::max(min_distance_, 2.0 * formation_design::AMIGOBOT_RADIUS);
    pnh.param("stale_at", stale_at_, 20.0);
    pnh.param("stale_for", stale_for_, 2.0);
    pnh.param("kill_at", kill_at_, 20.0);
    pnh.param("kill_robot", kill_robot_, std::string("robot2"));
    pnh.param("expect_collision", expect_collision_, false);
    pnh.param("check_true_speeds", check_true_speeds_, false);
    pnh.param("max_observer_error", max_observer_error_, 0.0);
    pnh.param("start_timeout", start_timeout_, 60.0);
    const int n = design_.robotCount();
    poses_.resize(n);
    pending_states_.resize(n);
    ros::param::get("/formation/sync", sync_mode_);
    histories_.resize(n);
    have_pose_.assign(n, false);
    last_cmd_.resize(n);
    last_cmd_time_.assign(n, -1.0);
    first_cmd_time_.assign(n, -1.0);
    first_zero_after_cut_.assign(n, -1.0);
    was_running_.assign(n, false);
    first_running_.assign(n, -1.0);
    safety_time_.assign(n, -1.0);
    last_state_.resize(n);
    for (int i = 0; i < n; ++i)
    {
      const std::string& robot = design_.robots[i];
      subs_.push_back(nh_.subscribe<nav_msgs::Odometry>(
          robot + "/ground_truth", 1000, [this, i](const nav_msgs::Odometry::ConstPtr& m) { onPose(i, m); }));
      subs_.push_back(nh_.subscribe<ObserverState>(robot + "/observer_state", 1000,
                                                   [this, i](const ObserverState::ConstPtr& m) { onState(i, m); }));
      subs_.push_back(nh_.subscribe<geometry_msgs::Twist>(
          robot + "/cmd_vel", 1000, [this, i](const geometry_msgs::Twist::ConstPtr& m) { onCmd(i, m); }));
      // The sonar safety layer's cumulative intervention time (latched; absent without the layer).
      subs_.push_back(nh_.subscribe<std_msgs::Float64>(robot + "/safety_intervention_time", 5,
                                                       [this, i](const std_msgs::Float64::ConstPtr& m) {
                                                         std::lock_guard<std::mutex> lock(mutex_);
                                                         safety_time_[i] = m->data;
                                                       }));
    }
    const bool relay = check_ == "stale";
    // With a link emulator the checker judges from the broadcaster's own output (/platoon/state_sent: every
    // broadcast, undelayed) and watches what the controllers receive (/platoon/state) for the outage.
    std::string platoon_topic;
    pnh.param("platoon_topic", platoon_topic, std::string(relay ? "/platoon/state_raw" : "/platoon/state"));
    // Deep queues: flat out (sync mode) this checker, outside the loop, may lag behind; it must lose nothing.
    subs_.push_back(nh_.subscribe(platoon_topic, 1000, &FormationChecker::onPlatoon, this));
    if (relay)
    {
      relay_pub_ = nh_.advertise<PlatoonState>("/platoon/state", 1000);
      ParameterReader params(pnh);
      sync_ = std::make_unique<SyncPort>(params, pnh);
      params.throwIfAnyProblem();
    }
    else if (platoon_topic != "/platoon/state")
    {
      subs_.push_back(nh_.subscribe("/platoon/state", 20, &FormationChecker::onReceived, this));
    }
    subs_.push_back(nh_.subscribe("/amigobot_sim/collisions", 1, &FormationChecker::onCollisions, this));
    subs_.push_back(nh_.subscribe<std_msgs::Float64>(
        "/amigobot_sim/closest_wall", 1, [this](const std_msgs::Float64::ConstPtr& m) { closest_wall_ = m->data; }));
    subs_.push_back(nh_.subscribe("/diagnostics", 50, &FormationChecker::onDiagnostics, this));
    if (sync_ && sync_->enabled())
    {
      // Last: its callbacks relay onto what is set up above.
      raw_key_ = ros::names::resolve(platoon_topic);
      sync_->addProducer(sync_->simulatorTopic());
      sync_->addProducer("/platoon_broadcaster/sync");
      sync_->addInput(raw_key_);
      sync_->start(nh_, "", [this] { onSyncChange(); });
    }
  }

  // The AsyncSpinner outlives the fixture: unsubscribe first (shutdown waits for a callback in progress), so no
  // callback runs on members that are already destroyed.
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
    relay_pub_.shutdown();
  }

  void onPose(int i, const nav_msgs::Odometry::ConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto& q = m->pose.pose.orientation;
    const double stamp = m->header.stamp.toSec();
    auto& history = histories_[i];
    if (!history.empty() && stamp <= history.back().first)
    {
      return;
    }
    history.emplace_back(stamp, Pose2D{m->pose.pose.position.x, m->pose.pose.position.y, yawOf(q.x, q.y, q.z, q.w)});
    peak_true_v_ = std::max(peak_true_v_, std::abs(m->twist.twist.linear.x));
    peak_true_w_ = std::max(peak_true_w_, std::abs(m->twist.twist.angular.z));
    if (history.size() > 2000)
    {
      history.pop_front();
    }
    have_pose_[i] = true;
    drainJudged();
  }

  /// Judges, in stamp order, every broadcast whose ground truth has arrived from every robot, then every observer
  /// state whose broadcast has been judged. Flat out (sync mode) the messages of one instant come over different
  /// connections at different times: each is judged against the poses of its own stamp, never the newest ones.
  void drainJudged()
  {
    double covered = std::numeric_limits<double>::infinity();
    for (const auto& history : histories_)
    {
      covered = history.empty() ? -std::numeric_limits<double>::infinity() : std::min(covered, history.back().first);
    }
    while (!pending_broadcasts_.empty() && pending_broadcasts_.front()->header.stamp.toSec() <= covered + 1e-9)
    {
      judgeBroadcast(pending_broadcasts_.front());
      last_judged_stamp_ = pending_broadcasts_.front()->header.stamp.toSec();
      pending_broadcasts_.pop_front();
    }
    for (std::size_t i = 0; i < pending_states_.size(); ++i)
    {
      auto& states = pending_states_[i];
      while (!states.empty() && states.front()->header.stamp.toSec() <= last_judged_stamp_ + 1e-9)
      {
        judgeObserver(static_cast<int>(i), states.front());
        states.pop_front();
      }
    }
  }

  void onCmd(int i, const geometry_msgs::Twist::ConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Flat out (sync mode) the clock this checker hears runs ahead of what it has received: a command is dated by
    // the robot's newest ground truth instead (within a period of its own).
    const double now = sync_mode_ && !histories_[i].empty() ? histories_[i].back().first : ros::Time::now().toSec();
    ++commands_;
    peak_v_ = std::max(peak_v_, std::abs(m->linear.x));
    peak_w_ = std::max(peak_w_, std::abs(m->angular.z));
    if (!std::isfinite(m->linear.x) || !std::isfinite(m->angular.z) ||
        std::abs(m->linear.x) > design_.limits.max_linear_speed * (1 + 1e-9) ||
        std::abs(m->angular.z) > design_.limits.max_angular_speed * (1 + 1e-9))
    {
      ++limit_violations_;
    }
    last_cmd_[i] = *m;
    last_cmd_time_[i] = now;
    if (first_cmd_time_[i] < 0.0)
    {
      first_cmd_time_[i] = now;
    }
    if (cut_start_ >= 0.0 && first_zero_after_cut_[i] < 0.0 && now >= cut_start_ && m->linear.x == 0.0 &&
        m->angular.z == 0.0)
    {
      first_zero_after_cut_[i] = now - cut_start_;
    }
    if (resumed_at_ >= 0.0 && now > resumed_at_ + 1.0 && std::abs(m->linear.x) > 0.05)
    {
      moving_after_resume_ = true;
    }
  }

  // A controller that stopped on its own (timeout) although nothing was disturbed: the loop did not keep up.
  void onState(int i, const ObserverState::ConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_states_[i].push_back(m);  // judged once the broadcast of its stamp is (drainJudged)
    drainJudged();
    if (m->running)
    {
      was_running_[i] = true;
      if (first_running_[i] < 0.0)
      {
        first_running_[i] = m->header.stamp.toSec();
      }
    }
    else if (was_running_[i] && !disturbed(ros::Time::now().toSec() + 0.5))
    {
      ++spurious_stops_;
      was_running_[i] = false;
      last_spurious_reason_ = m->robot + ": " + m->status;
    }
  }

  void onCollisions(const std_msgs::UInt32::ConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    collisions_ = m->data;
  }

  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& s : m->status)
    {
      if (s.level == diagnostic_msgs::DiagnosticStatus::ERROR && s.name.find("formation_control") != std::string::npos)
      {
        if (s.message.find("stale") != std::string::npos)
        {
          stale_reported_ = true;
        }
        if (s.message.find(kill_robot_ + " controller silent") != std::string::npos && killed_at_ >= 0.0 &&
            kill_reported_after_ < 0.0)
        {
          kill_reported_after_ = ros::Time::now().toSec() - killed_at_;
        }
      }
    }
  }

  // What the controllers receive, behind a link emulator (check "outage": when the broadcast came back).
  void onReceived(const PlatoonState::ConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (check_ == "outage" && cut_start_ >= 0.0 && resumed_at_ < 0.0 &&
        m->header.stamp.toSec() >= cut_start_ + stale_for_ - 1e-9)
    {
      resumed_at_ = ros::Time::now().toSec();
    }
  }

  void onPlatoon(const PlatoonState::ConstPtr& m)
  {
    const double t = m->header.stamp.toSec();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (first_broadcast_ < 0.0)
      {
        first_broadcast_ = t;
        if (check_ == "outage")
        {
          // The link's outages count from its first message, which the broadcaster sent at this stamp.
          cut_start_ = t + stale_at_;
        }
      }
    }
    if (relay_pub_ && sync_ && sync_->enabled())
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        relay_pending_.push_back(m);  // relayed (or withheld) at its period: onSyncChange
      }
      sync_->receivedId(raw_key_, m->sequence);
    }
    else if (relay_pub_)
    {
      relayOrWithhold(m);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    pending_broadcasts_.push_back(m);
    drainJudged();
  }

  /// The stale check's relay: the broadcast goes on to the controllers, or is withheld while the cut lasts.
  void relayOrWithhold(const PlatoonState::ConstPtr& m)
  {
    const double t = m->header.stamp.toSec();
    const bool cut = t >= stale_at_ && t < stale_at_ + stale_for_;
    if (!cut)
    {
      relay_pub_.publish(m);
      if (sync_)
      {
        sync_->publishedId("/platoon/state", m->sequence);
      }
      if (cut_start_ >= 0.0 && resumed_at_ < 0.0)
      {
        resumed_at_ = t;
      }
    }
    else if (cut_start_ < 0.0)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      cut_start_ = t;
    }
  }

  /// Sync mode (stale check): this checker relays the broadcast, so it is in the loop; it answers each period after
  /// relaying what the broadcaster announced.
  void onSyncChange()
  {
    while (sync_->ready())
    {
      std::vector<PlatoonState::ConstPtr> relay;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        relay.swap(relay_pending_);
      }
      for (const auto& m : relay)
      {
        relayOrWithhold(m);
      }
      sync_->answer();
    }
  }

  void judgeBroadcast(const PlatoonState::ConstPtr& m)
  {
    const double t = m->header.stamp.toSec();
    if (t > judge_until_ + 1e-9)
    {
      return;  // after the run's end: how far a flat-out run got before the checker stopped is not the run's
    }
    for (bool have : have_pose_)
    {
      if (!have)
      {
        return;
      }
    }
    if (windows_.empty() || m->event_id != last_event_id_)
    {
      windows_.push_back(Window());
      windows_.back().start = m->event_stamp.toSec();  // the checker may have started later
      windows_.back().shape = m->shape;
      last_event_id_ = m->event_id;
    }
    // Every robot's ground truth at the broadcast's stamp (interpolated; it has arrived, drainJudged).
    const double common = t;
    for (std::size_t i = 0; i < histories_.size(); ++i)
    {
      const auto& history = histories_[i];
      auto after = std::lower_bound(history.begin(), history.end(), common,
                                    [](const std::pair<double, Pose2D>& a, double t) { return a.first < t; });
      if (after == history.end() || (after == history.begin() && after->first > common))
      {
        return;  // not enough history yet
      }
      if (after->first == common || after == history.begin())
      {
        poses_[i] = after->second;
        continue;
      }
      const auto before = std::prev(after);
      const double f = (common - before->first) / (after->first - before->first);
      poses_[i].x = before->second.x + f * (after->second.x - before->second.x);
      poses_[i].y = before->second.y + f * (after->second.y - before->second.y);
      poses_[i].theta = before->second.theta + f * wrapAngle(after->second.theta - before->second.theta);
    }
    // The broadcast's path, evaluated on the checker's own ground truth (on a track: its own projections).
    frame_.shape = m->shape;
    frame_.segment = PathSegment{m->path_heading, m->path_point.x, m->path_point.y};
    const PlatoonEvaluation eval = evaluateFormation(design_, &frame_, poses_);
    const double error = std::max(eval.h.cwiseAbs().maxCoeff(), eval.theta_bar.cwiseAbs().maxCoeff());
    Vector truth(eval.theta_bar.size() + eval.h.size());
    truth << eval.theta_bar, eval.h;
    true_states_.push_back({t, static_cast<int>(m->mode), truth});
    if (true_states_.size() > 40)
    {
      true_states_.pop_front();
    }
    Window& w = windows_.back();
    if (error >= tolerance_)
    {
      w.last_violation = t;
      if (cut_start_ >= 0.0 && t >= cut_start_)
      {
        last_violation_after_cut_ = t;
      }
    }
    if (check_ == "outage" && t >= cut_start_ + stale_for_ + recovery_time_)
    {
      max_error_recovered_ = std::max(max_error_recovered_, error);
      ++recovered_samples_;
    }
    if (t >= w.start + settle_time_ && !disturbed(t))
    {
      if (error > w.max_error_settled)
      {
        std::ostringstream where;
        where << "t = " << t << " s (poses at " << common << " s), h = [" << eval.h.transpose() << "], theta_bar = ["
              << eval.theta_bar.transpose() << "]";
        w.worst = where.str();
      }
      w.max_error_settled = std::max(w.max_error_settled, error);
      ++w.settled_samples;
    }
    last_error_ = error;
    for (std::size_t i = 0; i < poses_.size(); ++i)
    {
      for (std::size_t j = i + 1; j < poses_.size(); ++j)
      {
        min_distance_seen_ =
            std::min(min_distance_seen_, std::hypot(poses_[i].x - poses_[j].x, poses_[i].y - poses_[j].y));
      }
    }
  }

  struct TrueState  ///< S = [theta_bar; h] from ground truth at a broadcast's stamp, and its control mode
  {
    double stamp = 0.0;
    int mode = 0;
    Vector state;
  };

  /// The observer error |z_i - L_i S|_inf, S from ground truth. The published z is the estimate for the next
  /// step, so it is compared with S at robot i's next state's stamp (same event, same control mode), once the
  /// window has settled; separately while the safety layer limited the robot (what it applied is what the
  /// observer integrates, so the error must stay as small).
  void judgeObserver(int i, const ObserverState::ConstPtr& m)
  {
    LastState& last = last_state_[i];
    const double t = m->header.stamp.toSec();
    const TrueState* truth = trueStateAt(t);
    const int mode = truth ? truth->mode : -1;
    if (truth && last.running && m->running && last.event_id == m->event_id && !last.z.empty() && !windows_.empty() &&
        t >= windows_.back().start + settle_time_ && !disturbed(t) && mode == last.mode && mode < design_.modeCount())
    {
      const Matrix& L = design_.mode(mode).observers[static_cast<size_t>(i)].L;
      if (L.rows() == static_cast<int>(last.z.size()) && L.cols() == truth->state.size())
      {
        const Vector z = Eigen::Map<const Vector>(last.z.data(), static_cast<Eigen::Index>(last.z.size()));
        const double e = (z - L * truth->state).cwiseAbs().maxCoeff();
        max_observer_error_seen_ = std::max(max_observer_error_seen_, e);
        ++observer_samples_;
        if (last.safety_limited)
        {
          max_observer_error_limited_ = std::max(max_observer_error_limited_, e);
          ++observer_samples_limited_;
        }
      }
    }
    last.running = m->running;
    last.event_id = m->event_id;
    last.z = m->z;
    last.safety_limited = m->safety_limited;
    last.mode = mode;
  }

  /// The ground-truth state of the broadcast stamped `t`; null if it is not among the recent ones.
  const TrueState* trueStateAt(double t) const
  {
    for (const auto& truth : true_states_)
    {
      if (std::abs(truth.stamp - t) <= 1e-6)
      {
        return &truth;
      }
    }
    return nullptr;
  }

  // The stale and kill checks disturb the formation on purpose: no settling is judged after the disturbance.
  bool disturbed(double t) const
  {
    // An outage disturbs from its start until recovery_time after it; the formation is judged again after that.
    const bool in_outage =
        check_ == "outage" && cut_start_ >= 0.0 && t >= cut_start_ && t < cut_start_ + stale_for_ + recovery_time_;
    return (check_ == "stale" && t >= stale_at_) || (check_ == "kill" && t >= kill_at_) || in_outage;
  }

  /// Waits until `until` [s] after the run's t = 0 (sim time 0, or on the wall clock the first broadcast).
  bool runUntil(double until) { return runUntilSimTime(time_origin_ + until); }

  /// Wall clock: t = 0 is the first broadcast (the robots' parts come up in their own time). False on timeout.
  bool waitForFirstBroadcast()
  {
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(start_timeout_);
    while (ros::ok() && ros::WallTime::now() < give_up)
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (first_broadcast_ >= 0.0)
        {
          time_origin_ = first_broadcast_;
          return true;
        }
      }
      ros::WallDuration(0.01).sleep();
    }
    return false;
  }

  void checkFormation()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::cout << std::fixed << std::setprecision(3) << "formation check '" << design_.name << "': " << windows_.size()
              << " windows, tolerance " << tolerance_ << ", settle_time " << settle_time_ << " s" << std::endl;
    ASSERT_FALSE(windows_.empty()) << "no broadcast with all ground-truth poses was seen";
    std::cout << "  safety layer intervention time:";
    for (std::size_t i = 0; i < safety_time_.size(); ++i)
    {
      std::cout << " " << design_.robots[i] << " "
                << (safety_time_[i] < 0.0 ? std::string("(no layer)") : std::to_string(safety_time_[i]) + " s");
    }
    std::cout << std::endl;
    if (expect_collision_)
    {
      // The run is meant to collide (e.g. cross3 without the safety layer): only that is judged.
      std::cout << "  expecting a collision: collisions " << collisions_ << ", min centre distance "
                << min_distance_seen_ << " m" << std::endl;
      EXPECT_GT(collisions_, 0u) << "the run was expected to collide";
      return;
    }
    for (std::size_t k = 0; k < windows_.size(); ++k)
    {
      const Window& w = windows_[k];
      const double settled_after = w.last_violation < 0.0 ? 0.0 : w.last_violation - w.start;
      std::cout << "  event " << k << " at t = " << w.start << " s, shape '" << w.shape << "': below tolerance "
                << settled_after << " s after the event, max error after settle_time " << w.max_error_settled << " ("
                << w.settled_samples << " samples)" << std::endl;
      if (!w.worst.empty())
      {
        std::cout << "    worst at " << w.worst << std::endl;
      }
      const bool last_window = k + 1 == windows_.size();
      if (!last_window || !disturbed(w.start + settle_time_))
      {
        EXPECT_GT(w.settled_samples, 0) << "event " << k << ": no time left after settle_time to judge";
      }
      EXPECT_LT(w.max_error_settled, tolerance_) << "event " << k << " at t = " << w.start;
    }
    std::cout << "  final formation error " << last_error_ << " (max |h|, |theta_bar| at the last broadcast)"
              << std::endl;
    std::cout << "  closest approach to a wall or box " << closest_wall_ << " m (surface; tracked up to 0.2 m)"
              << std::endl;
    std::cout << "  min centre distance " << min_distance_seen_ << " m, collisions " << collisions_ << ", peak |v| "
              << peak_v_ << " m/s, peak |omega| " << peak_w_ << " rad/s, " << commands_ << " commands; true peak |v| "
              << peak_true_v_ << " m/s, |omega| " << peak_true_w_ << " rad/s" << std::endl;
    if (check_true_speeds_)
    {
      // The robots' own speeds (not only the commands) within the limits, up to the speed report's rounding.
      EXPECT_LE(peak_true_v_, design_.limits.max_linear_speed + 0.005);
      EXPECT_LE(peak_true_w_, design_.limits.max_angular_speed + 0.005);
    }
    std::cout << "  controllers first running at";
    for (std::size_t i = 0; i < first_running_.size(); ++i)
    {
      std::cout << " " << design_.robots[i] << " " << first_running_[i] << " s";
    }
    std::cout << std::endl;
    std::cout << "  observer error |z - L S| after settle_time: max " << max_observer_error_seen_ << " ("
              << observer_samples_ << " samples), while the safety layer limited the robot: max "
              << max_observer_error_limited_ << " (" << observer_samples_limited_ << " samples)" << std::endl;
    if (max_observer_error_ > 0.0)
    {
      EXPECT_GT(observer_samples_, 0) << "no observer state to judge (decentralized runs only)";
      EXPECT_LT(max_observer_error_seen_, max_observer_error_);
      EXPECT_LT(max_observer_error_limited_, max_observer_error_);
    }
    std::cout << "  controller stops without a disturbance (loop did not keep up): " << spurious_stops_
              << (spurious_stops_ ? " (last: " + last_spurious_reason_ + ")" : std::string()) << std::endl;
    std::cout << "  first broadcast at t = " << first_broadcast_ << " s, first commands at";
    for (std::size_t i = 0; i < first_cmd_time_.size(); ++i)
    {
      std::cout << " " << design_.robots[i] << " " << first_cmd_time_[i] << " s";
    }
    std::cout << "; first running after the first broadcast:";
    for (std::size_t i = 0; i < first_running_.size(); ++i)
    {
      std::cout << " " << design_.robots[i] << " " << first_running_[i] - first_broadcast_ << " s";
    }
    std::cout << std::endl;
    EXPECT_GE(first_broadcast_, 0.0) << "no broadcast";
    for (std::size_t i = 0; i < first_cmd_time_.size(); ++i)
    {
      EXPECT_GE(first_cmd_time_[i], 0.0) << design_.robots[i] << " never commanded";
      // Sim time: everything listened from t = 0 (the broadcast runs at 20 Hz, each controller answers it). On
      // the wall clock nothing is paused: each robot's part comes up in its own time and starts from the
      // broadcast it first gets (the spread is printed above); only the settling is judged.
      if (ros::Time::isSimTime())
      {
        EXPECT_LT(first_broadcast_, START_LATENCY) << "the first broadcast came late: not every node listened at t = 0";
        EXPECT_LT(first_cmd_time_[i], START_LATENCY) << design_.robots[i] << "'s first command came late";
      }
    }
    EXPECT_EQ(collisions_, 0u);
    EXPECT_GE(closest_wall_, wall_clearance_) << "a robot came closer than " << wall_clearance_ << " m to a wall";
    EXPECT_GT(min_distance_seen_, min_distance_)
        << "centre distance at or below " << min_distance_ << " m (the robots' diameter, or ~min_distance)";
    EXPECT_EQ(limit_violations_, 0);
    EXPECT_GT(commands_, 0);
  }

  /// [s] of sim time after 0 by which the first broadcast and each robot's first command must have come.
  static constexpr double START_LATENCY = 0.5;

  ros::NodeHandle nh_;
  Design design_;
  FormationState frame_;
  std::string check_, kill_robot_;
  double duration_ = 0.0, settle_time_ = 0.0, tolerance_ = 0.05, min_distance_ = 0.0;
  double stale_at_ = 20.0, stale_for_ = 2.0, kill_at_ = 20.0;
  double recovery_time_ = 0.0;  ///< [s] after an outage before the formation is judged again
  double last_violation_after_cut_ = -1.0, max_error_recovered_ = 0.0;
  int recovered_samples_ = 0;
  std::vector<ros::Subscriber> subs_;
  bool sync_mode_ = false;  ///< /formation/sync
  ros::Publisher relay_pub_;
  std::unique_ptr<SyncPort> sync_;                     ///< the stale check's relay in sync mode
  std::vector<PlatoonState::ConstPtr> relay_pending_;  ///< sync mode: received, relayed at its period
  std::string raw_key_;
  std::mutex mutex_;
  std::vector<Pose2D> poses_;
  std::deque<PlatoonState::ConstPtr> pending_broadcasts_;            ///< not yet judged (drainJudged)
  std::vector<std::deque<ObserverState::ConstPtr>> pending_states_;  ///< per robot, not yet judged
  double last_judged_stamp_ = -std::numeric_limits<double>::infinity();
  double judge_until_ = std::numeric_limits<double>::infinity();  ///< [s] the run's end: later broadcasts not judged
  /// Ground truth per robot (stamp [s], pose): the robots' messages do not arrive together, so the checker
  /// evaluates every robot at one common time by interpolation.
  std::vector<std::deque<std::pair<double, Pose2D>>> histories_;
  std::vector<bool> have_pose_, was_running_;
  int spurious_stops_ = 0;
  std::vector<double> first_running_;  ///< [s] when each robot's controller first ran
  std::string last_spurious_reason_;
  std::vector<geometry_msgs::Twist> last_cmd_;
  std::vector<double> last_cmd_time_, first_cmd_time_, first_zero_after_cut_;
  double first_broadcast_ = -1.0;
  std::vector<Window> windows_;
  uint32_t last_event_id_ = 0, collisions_ = 0;
  double closest_wall_ = std::numeric_limits<double>::infinity();  ///< the simulator's, surface [m]
  double wall_clearance_ = 0.05;                                   ///< [m] required to walls and boxes
  double min_distance_seen_ = std::numeric_limits<double>::infinity();
  double peak_v_ = 0.0, peak_w_ = 0.0, last_error_ = 0.0;
  int commands_ = 0, limit_violations_ = 0;
  double cut_start_ = -1.0, resumed_at_ = -1.0, killed_at_ = -1.0, kill_reported_after_ = -1.0;
  bool stale_reported_ = false, moving_after_resume_ = false;
  bool expect_collision_ = false;
  bool check_true_speeds_ = false;                ///< judge the ground truth's speeds against the limits too
  double peak_true_v_ = 0.0, peak_true_w_ = 0.0;  ///< from the ground truth's twist
  double start_timeout_ = 60.0;                   ///< [s] wall clock: how long to wait for the first broadcast
  double time_origin_ = 0.0;                      ///< [s] the run's t = 0 (wall clock: the first broadcast)
  std::deque<TrueState> true_states_;
  struct LastState  ///< a robot's previous observer_state, for the next one's comparison
  {
    bool running = false, safety_limited = false;
    uint32_t event_id = 0;
    int mode = -1;
    std::vector<double> z;
  };
  std::vector<LastState> last_state_;
  double max_observer_error_ = 0.0;  ///< > 0: the bound judged (decentralized); 0: only printed
  double max_observer_error_seen_ = 0.0, max_observer_error_limited_ = 0.0;
  int observer_samples_ = 0, observer_samples_limited_ = 0;
  std::vector<double> safety_time_;  ///< [s] per robot, from its safety layer (-1: none heard)
};

TEST_F(FormationChecker, Run)
{
  // The simulator holds the clock at 0 until this checker and every node listen: the scenario runs from t = 0.
  if (!ros::Time::isSimTime())
  {
    ASSERT_TRUE(waitForFirstBroadcast()) << "no broadcast within " << start_timeout_ << " s (wall clock)";
  }
  double until = duration_;
  if (check_ == "kill")
  {
    ASSERT_TRUE(runUntil(kill_at_)) << "the simulated clock stopped";
    const std::string node = "/" + kill_robot_ + "/observer_controller";
    ASSERT_TRUE(killNode(node)) << "could not kill " << node;
    std::lock_guard<std::mutex> lock(mutex_);
    killed_at_ = ros::Time::now().toSec();
    until = std::max(duration_, killed_at_ + 5.0);
  }
  if (ros::Time::isSimTime())
  {
    // On sim time `until` is the run's end; on the wall clock (the stand-in fleet) the run ends on its own.
    std::lock_guard<std::mutex> lock(mutex_);
    judge_until_ = until;
  }
  ASSERT_TRUE(runUntil(until)) << "the simulated clock stopped";
  // Flat out the clock runs ahead of what this checker has judged: judge everything up to `until` first.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(15.0);
  while (ros::ok() && ros::WallTime::now() < give_up)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (last_judged_stamp_ >= until - 0.1)
      {
        break;
      }
    }
    ros::WallDuration(0.01).sleep();
  }
  checkFormation();
  std::lock_guard<std::mutex> lock(mutex_);
  if (check_ == "stale" || check_ == "outage")
  {
    std::cout << (check_ == "stale" ? "stale broadcast" : "link outage") << " from t = " << cut_start_ << " s for "
              << stale_for_ << " s: commands zero after";
    for (std::size_t i = 0; i < first_zero_after_cut_.size(); ++i)
    {
      std::cout << " " << design_.robots[i] << " " << first_zero_after_cut_[i] << " s";
      EXPECT_GE(first_zero_after_cut_[i], 0.0) << design_.robots[i] << " never stopped";
      EXPECT_LT(first_zero_after_cut_[i], 0.5) << design_.robots[i];
    }
    std::cout << "; resumed at t = " << resumed_at_ << " s" << std::endl;
    EXPECT_TRUE(stale_reported_) << "no diagnostics said the broadcast was stale";
    EXPECT_TRUE(moving_after_resume_) << "the robots did not resume";
  }
  if (check_ == "outage")
  {
    std::cout << "after the outage: last formation error above tolerance at t = " << last_violation_after_cut_ << " s ("
              << std::max(0.0, last_violation_after_cut_ - cut_start_ - stale_for_)
              << " s after it ended), max error from " << recovery_time_ << " s after it " << max_error_recovered_
              << " (" << recovered_samples_ << " samples)" << std::endl;
    EXPECT_GT(recovered_samples_, 0) << "no time left after the recovery time to judge";
    EXPECT_LT(max_error_recovered_, tolerance_) << "the formation did not recover after the outage";
  }
  if (check_ == "kill")
  {
    std::cout << "killed " << kill_robot_ << "'s controller at t = " << killed_at_ << " s: reported after "
              << kill_reported_after_ << " s" << std::endl;
    EXPECT_GE(kill_reported_after_, 0.0) << "the broadcaster never reported the silent controller";
    EXPECT_LT(kill_reported_after_, 3.0);
    // The others were halted: their latest commands are zero.
    for (std::size_t i = 0; i < last_cmd_.size(); ++i)
    {
      if (design_.robots[i] == kill_robot_)
      {
        continue;
      }
      EXPECT_EQ(last_cmd_[i].linear.x, 0.0) << design_.robots[i];
      EXPECT_EQ(last_cmd_[i].angular.z, 0.0) << design_.robots[i];
    }
  }
}

}  // namespace
}  // namespace formation_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "formation_checker");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
