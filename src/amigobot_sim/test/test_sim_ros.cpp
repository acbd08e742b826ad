// rostest against the running node (sim_ros.test): rate factor 4, robots alpha and beta in the test arena.
#include <gtest/gtest.h>

#include <cmath>
#include <mutex>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Range.h>
#include <std_msgs/UInt32.h>
#include <std_srvs/SetBool.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

namespace
{
template <typename M>
typename M::ConstPtr waitFor(const std::string& topic, double wall_seconds = 10.0)
{
  // ros::topic::waitForMessage's timeout runs on sim time here; poll on wall time instead.
  typename M::ConstPtr received;
  ros::NodeHandle nh;
  ros::Subscriber sub = nh.subscribe<M>(topic, 1, [&received](const typename M::ConstPtr& msg) { received = msg; });
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (!received && ros::ok() && ros::WallTime::now() < deadline)
  {
    ros::spinOnce();
    ros::WallDuration(0.005).sleep();
  }
  return received;
}

// Latest ground truth of one robot, kept up to date by spinning.
struct Tracker
{
  explicit Tracker(const std::string& robot)
  {
    ros::NodeHandle nh;
    sub = nh.subscribe<nav_msgs::Odometry>(robot + "/ground_truth", 10,
                                           [this](const nav_msgs::Odometry::ConstPtr& msg) { last = msg; });
    odom_sub = nh.subscribe<nav_msgs::Odometry>(robot + "/odom", 10,
                                                [this](const nav_msgs::Odometry::ConstPtr& msg) { odom = msg; });
  }
  ros::Subscriber sub;
  ros::Subscriber odom_sub;
  nav_msgs::Odometry::ConstPtr last;
  nav_msgs::Odometry::ConstPtr odom;
};

void spinFor(double wall_seconds)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    ros::spinOnce();
    ros::WallDuration(0.002).sleep();
  }
}

// Publishes a command at 20 Hz wall (5 Hz simulated at 4x: well inside the 0.5 s watchdog) for wall_seconds.
void command(ros::Publisher& pub, double v, double w, double wall_seconds)
{
  geometry_msgs::Twist twist;
  twist.linear.x = v;
  twist.angular.z = w;
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    pub.publish(twist);
    spinFor(0.05);
  }
}

ros::Publisher commandPublisher(const std::string& robot)
{
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<geometry_msgs::Twist>(robot + "/cmd_vel", 10);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(5.0);
  while (pub.getNumSubscribers() == 0 && ros::WallTime::now() < deadline)
  {
    spinFor(0.02);
  }
  return pub;
}
}  // namespace

TEST(SimRos, ClockAdvancesAtTheRequestedFactor)
{
  rosgraph_msgs::Clock::ConstPtr last;
  ros::NodeHandle nh;
  ros::Subscriber sub = nh.subscribe<rosgraph_msgs::Clock>(
      "/clock", 100, [&last](const rosgraph_msgs::Clock::ConstPtr& msg) { last = msg; });
  spinFor(1.0);
  ASSERT_TRUE(last);
  const double sim0 = last->clock.toSec();
  const ros::WallTime wall0 = ros::WallTime::now();
  spinFor(3.0);
  const double ratio = (last->clock.toSec() - sim0) / (ros::WallTime::now() - wall0).toSec();
  EXPECT_NEAR(ratio, 4.0, 0.4);
}

TEST(SimRos, EveryTopicFrameAndServiceExists)
{
  for (const std::string robot : {"alpha", "beta"})
  {
    const auto odom = waitFor<nav_msgs::Odometry>(robot + "/odom");
    ASSERT_TRUE(odom) << robot;
    EXPECT_EQ(odom->header.frame_id, robot + "/odom");
    EXPECT_EQ(odom->child_frame_id, robot + "/base_link");
    EXPECT_GT(odom->pose.covariance[0], 0.0);
    const auto truth = waitFor<nav_msgs::Odometry>(robot + "/ground_truth");
    ASSERT_TRUE(truth) << robot;
    EXPECT_EQ(truth->header.frame_id, "map");
    for (int k = 0; k < 8; ++k)
    {
      const auto range = waitFor<sensor_msgs::Range>(robot + "/sonar/" + std::to_string(k));
      ASSERT_TRUE(range) << robot << " sonar " << k;
      EXPECT_EQ(range->header.frame_id, robot + "/sonar_" + std::to_string(k));
      EXPECT_EQ(range->radiation_type, sensor_msgs::Range::ULTRASOUND);
      EXPECT_NEAR(range->field_of_view, 30.0 * M_PI / 180.0, 1e-6);
      EXPECT_FLOAT_EQ(range->max_range, 5.0f);
      // In the 6 m arena every transducer has a wall within 5 m... unless it looks at the other robot first.
      EXPECT_LE(range->range, 5.0f) << robot << " sonar " << k;
    }
    EXPECT_TRUE(ros::service::exists(robot + "/enable_motors", false)) << robot;
  }
  const auto map = waitFor<nav_msgs::OccupancyGrid>("/map");
  ASSERT_TRUE(map);
  EXPECT_GT(map->info.width, 600u);
  EXPECT_NEAR(map->info.resolution, 0.01, 1e-6);
  const auto collisions = waitFor<std_msgs::UInt32>("/amigobot_sim/collisions");
  ASSERT_TRUE(collisions);
  EXPECT_EQ(collisions->data, 0u);
  const auto diagnostics = waitFor<diagnostic_msgs::DiagnosticArray>("/diagnostics");
  ASSERT_TRUE(diagnostics);
  bool found_alpha = false;
  for (const auto& status : diagnostics->status)
  {
    found_alpha = found_alpha || status.name == "amigobot_sim: alpha";
  }
  EXPECT_TRUE(found_alpha);
  for (const std::string service : {"/amigobot_sim/reset", "/amigobot_sim/set_pose", "/amigobot_sim/step"})
  {
    EXPECT_TRUE(ros::service::exists(service, false)) << service;
  }

  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  spinFor(1.0);
  std::string error;
  for (const std::string robot : {"alpha", "beta"})
  {
    EXPECT_TRUE(buffer.canTransform("map", robot + "/base_link", ros::Time(0), &error)) << error;
    EXPECT_TRUE(buffer.canTransform(robot + "/base_link", robot + "/sonar_7", ros::Time(0), &error)) << error;
  }
  const auto beta_odom = buffer.lookupTransform("map", "beta/odom", ros::Time(0));
  EXPECT_NEAR(beta_odom.transform.translation.x, -1.0, 1e-9);  // the spec's initial pose
  EXPECT_NEAR(beta_odom.transform.translation.y, -0.5, 1e-9);
  EXPECT_NEAR(beta_odom.transform.rotation.z, std::sin(M_PI / 4), 1e-9);
}

TEST(SimRos, CmdVelMovesARobotAndTheWatchdogStopsIt)
{
  Tracker alpha("alpha");
  ros::Publisher pub = commandPublisher("alpha");
  spinFor(0.3);
  ASSERT_TRUE(alpha.last);
  const double x0 = alpha.last->pose.pose.position.x;
  command(pub, 0.3, 0.0, 1.5);  // about 6 s simulated
  ASSERT_TRUE(alpha.last);
  EXPECT_NEAR(alpha.last->twist.twist.linear.x, 0.3, 1e-9);
  const double moved = alpha.last->pose.pose.position.x - x0;
  EXPECT_GT(moved, 1.0);
  EXPECT_LT(moved, 2.0);
  // Odometry (noise on) stays close to the truth over 1.5 m.
  ASSERT_TRUE(alpha.odom);
  EXPECT_NEAR(alpha.odom->pose.pose.position.x, alpha.last->pose.pose.position.x, 0.1);
  // No more commands: after the 0.5 s watchdog the robot brakes (0.3 m/s at 0.3 m/s^2: 1 s) and stays stopped.
  const ros::Time last_command = ros::Time::now();
  double stopped_at = -1.0;
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(3.0);
  while (ros::WallTime::now() < deadline && stopped_at < 0.0)
  {
    spinFor(0.01);
    if (alpha.last->twist.twist.linear.x == 0.0)
    {
      stopped_at = (alpha.last->header.stamp - last_command).toSec();
    }
  }
  ASSERT_GT(stopped_at, 0.0) << "the watchdog did not stop the robot";
  EXPECT_GT(stopped_at, 1.2);  // 0.5 s watchdog + 1 s of braking, less the command's age
  EXPECT_LT(stopped_at, 2.0);
  const double rest = alpha.last->pose.pose.position.x;
  spinFor(0.5);
  EXPECT_EQ(alpha.last->pose.pose.position.x, rest);
}

TEST(SimRos, NonFiniteCommandIsRejectedAndMotorsCanBeDisabled)
{
  Tracker beta("beta");
  ros::Publisher pub = commandPublisher("beta");
  command(pub, 0.2, 0.0, 1.0);
  ASSERT_TRUE(beta.last);
  ASSERT_GT(beta.last->twist.twist.linear.x, 0.15);
  command(pub, std::nan(""), 0.0, 1.0);  // keeps sending NaN: must brake to a stop, not keep going
  EXPECT_EQ(beta.last->twist.twist.linear.x, 0.0);
  EXPECT_TRUE(std::isfinite(beta.last->pose.pose.position.y));

  std_srvs::SetBool disable;
  disable.request.data = false;
  ASSERT_TRUE(ros::service::call("beta/enable_motors", disable));
  EXPECT_TRUE(disable.response.success);
  const double y0 = beta.last->pose.pose.position.y;
  command(pub, 0.3, 0.0, 0.75);
  EXPECT_EQ(beta.last->pose.pose.position.y, y0);
  disable.request.data = true;
  ASSERT_TRUE(ros::service::call("beta/enable_motors", disable));
  command(pub, 0.3, 0.0, 0.75);
  EXPECT_GT(beta.last->pose.pose.position.y, y0 + 0.05);  // beta faces +y
}
