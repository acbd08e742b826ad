// rostest: amigobot_driver_node (namespace robot1) against an in-process emulated amigo-sh on a pty.
// cmd_vel moves the robot, odom follows the emulator's true pose within 1 cm over a 5 m drive (crossing the
// 15-bit position wrap), the watchdog stops it, sonar topics carry the emulator's ranges.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <mutex>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/BatteryState.h>
#include <sensor_msgs/Range.h>
#include <std_msgs/Bool.h>
#include <std_srvs/SetBool.h>
#include <tf2/utils.h>
#include <tf2_ros/transform_listener.h>

#include "amigobot_driver/emulator.h"

namespace amigobot_driver
{
namespace
{
class Harness
{
public:
  Harness() : emulator_(options()), listener_(tf_buffer_)
  {
    ros::NodeHandle pnh("~");
    std::string pty;
    if (!pnh.getParam("pty", pty))
    {
      throw std::runtime_error("~pty not set");
    }
    emulator_.startPty(pty);
    cmd_pub = nh_.advertise<geometry_msgs::Twist>("/robot1/cmd_vel", 10);
    odom_sub_ = nh_.subscribe("/robot1/odom", 50, &Harness::onOdom, this);
    motor_sub_ = nh_.subscribe("/robot1/motor_state", 5, &Harness::onMotorState, this);
    battery_sub_ = nh_.subscribe("/robot1/battery", 5, &Harness::onBattery, this);
    diag_sub_ = nh_.subscribe("/diagnostics", 20, &Harness::onDiagnostics, this);
    for (int k = 0; k < 8; ++k)
    {
      sonar_subs_[static_cast<size_t>(k)] = nh_.subscribe<sensor_msgs::Range>(
          "/robot1/sonar/" + std::to_string(k), 10, [this, k](const sensor_msgs::Range::ConstPtr& msg) {
            std::lock_guard<std::mutex> lock(mutex);
            sonar[static_cast<size_t>(k)] = *msg;
            sonar_received[static_cast<size_t>(k)] = ros::Time::now();
          });
    }
  }

  static EmulatorOptions options()
  {
    EmulatorOptions o;
    o.name = "rostest_bot";
    o.walls = squareRoom(3.0);
    o.raw_offset_x_mm = 30000.0;  // the firmware's x counter wraps 2.77 m into the drive
    o.trans_accel_mm_s2 = o.trans_decel_mm_s2 = 1000.0;
    o.rot_accel_deg_s2 = o.rot_decel_deg_s2 = 300.0;
    return o;
  }

  void onOdom(const nav_msgs::Odometry::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (odom_count > 0)
    {
      path_length += std::hypot(msg->pose.pose.position.x - odom.pose.pose.position.x,
                                msg->pose.pose.position.y - odom.pose.pose.position.y);
    }
    odom = *msg;
    ++odom_count;
  }
  void onMotorState(const std_msgs::Bool::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex);
    motor_state = msg->data ? 1 : 0;
  }
  void onBattery(const sensor_msgs::BatteryState::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex);
    battery_volts = msg->voltage;
  }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& s : msg->status)
    {
      if (s.name.find("robot1: connection") != std::string::npos)
      {
        connection_level = s.level;
      }
      if (s.name.find("robot1: cmd_vel watchdog") != std::string::npos)
      {
        watchdog_level = s.level;
      }
    }
  }

  void command(double v, double w)
  {
    geometry_msgs::Twist t;
    t.linear.x = v;
    t.angular.z = w;
    cmd_pub.publish(t);
  }
  // Publishes (v, w) at 20 Hz for duration_s.
  void drive(double v, double w, double duration_s)
  {
    ros::WallRate rate(20.0);
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(duration_s);
    while (ros::WallTime::now() < end)
    {
      command(v, w);
      rate.sleep();
    }
  }

  template <typename Pred>
  bool waitUntil(Pred pred, double timeout_s)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (ros::WallTime::now() < end)
    {
      if (pred())
      {
        return true;
      }
      ros::WallDuration(0.005).sleep();
    }
    return pred();
  }

  RobotEmulator& emulator() { return emulator_; }
  tf2_ros::Buffer& tf() { return tf_buffer_; }

  std::mutex mutex;
  nav_msgs::Odometry odom;
  uint64_t odom_count = 0;
  double path_length = 0.0;
  int motor_state = -1;
  double battery_volts = 0.0;
  int connection_level = -1;
  int watchdog_level = -1;
  std::array<sensor_msgs::Range, 8> sonar;
  std::array<ros::Time, 8> sonar_received;
  ros::Publisher cmd_pub;

private:
  ros::NodeHandle nh_;
  RobotEmulator emulator_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener listener_;
  ros::Subscriber odom_sub_, motor_sub_, battery_sub_, diag_sub_;
  std::array<ros::Subscriber, 8> sonar_subs_;
};

Harness& harness()
{
  static Harness h;
  return h;
}

// Waits for a fresh reading on every transducer at rest and compares it with what the emulator sent.
int checkSonarsMatchEmulator(Harness& h)
{
  const ros::Time since = ros::Time::now();
  EXPECT_TRUE(h.waitUntil(
      [&] {
        std::lock_guard<std::mutex> lock(h.mutex);
        for (const auto& t : h.sonar_received)
        {
          if (t <= since)
          {
            return false;
          }
        }
        return true;
      },
      3.0));
  const EmulatorState state = h.emulator().state();
  std::lock_guard<std::mutex> lock(h.mutex);
  int no_echo = 0;
  for (size_t k = 0; k < 8; ++k)
  {
    const auto& r = h.sonar[k];
    EXPECT_EQ("robot1/sonar_" + std::to_string(k), r.header.frame_id);
    EXPECT_EQ(sensor_msgs::Range::ULTRASOUND, r.radiation_type);
    EXPECT_FLOAT_EQ(5.0f, r.max_range);
    if (state.last_sonar_mm[k] >= 5000)
    {
      EXPECT_TRUE(std::isinf(r.range) && r.range > 0) << "transducer " << k << " range " << r.range;
      ++no_echo;
    }
    else
    {
      EXPECT_NEAR(state.last_sonar_mm[k] / 1000.0, r.range, 1e-6) << "transducer " << k;
    }
  }
  return no_echo;
}
}  // namespace

TEST(DriverEmulator, ConnectsAndPublishesOdometryAtTheSipRate)
{
  Harness& h = harness();
  ASSERT_TRUE(h.waitUntil([&] { return h.emulator().state().session == EmulatorState::OPEN; }, 15.0));
  ASSERT_TRUE(h.waitUntil(
      [&] {
        std::lock_guard<std::mutex> lock(h.mutex);
        return h.odom_count > 0;
      },
      5.0));
  uint64_t before = 0;
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    before = h.odom_count;
    EXPECT_EQ("robot1/odom", h.odom.header.frame_id);
    EXPECT_EQ("robot1/base_link", h.odom.child_frame_id);
    EXPECT_NEAR(0.0, h.odom.pose.pose.position.x, 1e-9);
  }
  ros::WallDuration(2.0).sleep();
  std::lock_guard<std::mutex> lock(h.mutex);
  EXPECT_NEAR(20.0, static_cast<double>(h.odom_count - before), 2.5);  // 10 Hz SIPs
  EXPECT_TRUE(h.emulator().state().motors_enabled);
  EXPECT_EQ(1, h.motor_state);
  EXPECT_NEAR(13.0, h.battery_volts, 0.05);
}

TEST(DriverEmulator, SonarTopicsCarryTheEmulatorRanges)
{
  Harness& h = harness();
  EXPECT_EQ(0, checkSonarsMatchEmulator(h));  // every wall of the 6 m room is within 5 m
  std::lock_guard<std::mutex> lock(h.mutex);
  // Independent geometry: transducer 2 at (0.144, 0.03) looking 15 deg left, wall at x = 3.
  EXPECT_NEAR((3.0 - 0.144) / std::cos(15.0 * M_PI / 180.0), h.sonar[2].range, 0.002);
  // Transducer 0 at (0.07, 0.1) looking left, wall at y = 3.
  EXPECT_NEAR(2.9, h.sonar[0].range, 0.002);
}

TEST(DriverEmulator, EnableMotorsServiceAndMotorState)
{
  Harness& h = harness();
  ros::NodeHandle nh;
  ros::ServiceClient client = nh.serviceClient<std_srvs::SetBool>("/robot1/enable_motors");
  ASSERT_TRUE(client.waitForExistence(ros::Duration(5.0)));
  std_srvs::SetBool srv;
  srv.request.data = false;
  ASSERT_TRUE(client.call(srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_TRUE(h.waitUntil([&] { return !h.emulator().state().motors_enabled; }, 1.0));
  EXPECT_TRUE(h.waitUntil(
      [&] {
        std::lock_guard<std::mutex> lock(h.mutex);
        return h.motor_state == 0;
      },
      1.0));
  srv.request.data = true;
  ASSERT_TRUE(client.call(srv));
  EXPECT_TRUE(h.waitUntil([&] { return h.emulator().state().motors_enabled; }, 1.0));
  EXPECT_TRUE(h.waitUntil(
      [&] {
        std::lock_guard<std::mutex> lock(h.mutex);
        return h.motor_state == 1;
      },
      1.0));
}

TEST(DriverEmulator, CmdVelDrivesTheRobotAndOdomFollowsTheTruePoseOverFiveMetres)
{
  Harness& h = harness();
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    h.path_length = 0.0;
  }
  h.drive(0.8, 0.0, 4.0);  // about 2.9 m, crossing the 15-bit wrap of the x counter
  h.drive(0.5, 0.5, 2.0);  // a 1 m arc turning 1 rad
  h.drive(0.8, 0.0, 1.8);
  h.drive(0.0, 0.0, 1.5);  // come to rest
  const EmulatorState state = h.emulator().state();
  EXPECT_EQ(0.0, state.v_mm_s);
  std::lock_guard<std::mutex> lock(h.mutex);
  EXPECT_GT(h.path_length, 5.0);
  const auto& p = h.odom.pose.pose;
  EXPECT_NEAR(state.true_pose.x, p.position.x, 0.01);
  EXPECT_NEAR(state.true_pose.y, p.position.y, 0.01);
  EXPECT_NEAR(state.true_pose.theta, tf2::getYaw(p.orientation), 0.01);
  RecordProperty("odom_error_x_mm", std::to_string(1000.0 * std::abs(state.true_pose.x - p.position.x)));
  RecordProperty("odom_error_y_mm", std::to_string(1000.0 * std::abs(state.true_pose.y - p.position.y)));
  std::printf("5 m drive: path %.3f m, true (%.4f, %.4f, %.4f), odom (%.4f, %.4f, %.4f)\n", h.path_length,
              state.true_pose.x, state.true_pose.y, state.true_pose.theta, p.position.x, p.position.y,
              tf2::getYaw(p.orientation));
}

TEST(DriverEmulator, TfChainsMapOdomAndBaseLinkFromTheInitialPose)
{
  Harness& h = harness();
  geometry_msgs::TransformStamped t;
  ASSERT_TRUE(h.waitUntil([&] { return h.tf().canTransform("map", "robot1/base_link", ros::Time(0)); }, 3.0));
  t = h.tf().lookupTransform("map", "robot1/base_link", ros::Time(0));
  nav_msgs::Odometry odom;
  {
    std::lock_guard<std::mutex> lock(h.mutex);
    odom = h.odom;
  }
  const double c = std::cos(0.5);
  const double s = std::sin(0.5);
  const auto& o = odom.pose.pose.position;
  EXPECT_NEAR(1.0 + c * o.x - s * o.y, t.transform.translation.x, 0.01);
  EXPECT_NEAR(2.0 + s * o.x + c * o.y, t.transform.translation.y, 0.01);
  EXPECT_TRUE(h.tf().canTransform("robot1/base_link", "robot1/sonar_7", ros::Time(0)));
}

TEST(DriverEmulator, SonarReportsNoEchoAsPositiveInfinity)
{
  Harness& h = harness();
  // The robot drove through the x = 3 wall (the emulator has no collisions): some transducers see nothing.
  EXPECT_GE(checkSonarsMatchEmulator(h), 1);
}

TEST(DriverEmulator, WatchdogStopsTheRobotWhenCmdVelStops)
{
  Harness& h = harness();
  h.command(0.3, 0.0);
  const ros::WallTime sent = ros::WallTime::now();
  ASSERT_TRUE(h.waitUntil([&] { return h.emulator().state().target_v_mm_s == 300.0; }, 0.5));
  ASSERT_TRUE(h.waitUntil([&] { return h.emulator().state().target_v_mm_s == 0.0; }, 2.0));
  const double stopped_after = (ros::WallTime::now() - sent).toSec();
  EXPECT_GT(stopped_after, 0.28);
  EXPECT_LT(stopped_after, 0.45);
  std::printf("watchdog: stop command %.3f s after the last cmd_vel (cmd_vel_timeout 0.3 s)\n", stopped_after);
  EXPECT_TRUE(h.waitUntil([&] { return h.emulator().state().v_mm_s == 0.0; }, 1.0));
  EXPECT_TRUE(h.waitUntil(
      [&] {
        std::lock_guard<std::mutex> lock(h.mutex);
        return h.watchdog_level == diagnostic_msgs::DiagnosticStatus::WARN;
      },
      2.5));
}

TEST(DriverEmulator, NanCmdVelStopsTheRobot)
{
  Harness& h = harness();
  h.command(0.3, 0.0);
  ASSERT_TRUE(h.waitUntil([&] { return h.emulator().state().target_v_mm_s == 300.0; }, 0.5));
  h.command(std::numeric_limits<double>::quiet_NaN(), 0.0);
  EXPECT_TRUE(h.waitUntil([&] { return h.emulator().state().target_v_mm_s == 0.0; }, 0.2));
}

TEST(DriverEmulator, DiagnosticsReportTheConnection)
{
  Harness& h = harness();
  EXPECT_TRUE(h.waitUntil(
      [&] {
        std::lock_guard<std::mutex> lock(h.mutex);
        return h.connection_level == diagnostic_msgs::DiagnosticStatus::OK;
      },
      2.5));
}

}  // namespace amigobot_driver
