// The link emulator node against the real ROS transport (wall clock): delivered fraction, delay and reordering of a
// lossy link, and a link of a declared type that is advertised before its first message.
#include "formation_control/PlatoonState.h"

#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>
#include <functional>
#include <mutex>
#include <set>
#include <vector>

namespace formation_control
{
namespace
{
bool waitFor(const std::function<bool()>& condition, double seconds)
{
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(seconds);
  while (!condition() && ros::WallTime::now() < until && ros::ok())
  {
    ros::WallDuration(0.01).sleep();
  }
  return condition();
}

TEST(LinkEmulator, DelaysDropsAndReordersLikeItsModel)
{
  ros::NodeHandle nh;
  std::mutex mutex;
  std::vector<double> delays;  // [s] wall
  std::vector<int> order;
  ros::Subscriber sub = nh.subscribe<geometry_msgs::Twist>(
      "/link_test/received", 1000,
      [&](const geometry_msgs::Twist::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        delays.push_back(ros::WallTime::now().toSec() - m->angular.z);
        order.push_back(static_cast<int>(m->linear.x));
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::Publisher pub = nh.advertise<geometry_msgs::Twist>("/link_test/sent", 1000);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0; }, 20.0)) << "the link did not subscribe";
  // Type any: the link advertises `out` with the first message's type, then the subscriber connects.
  geometry_msgs::Twist first;
  first.linear.x = -1;
  pub.publish(first);
  ASSERT_TRUE(waitFor([&] { return sub.getNumPublishers() > 0; }, 20.0)) << "the link never advertised its output";
  ros::WallDuration(0.5).sleep();
  {
    std::lock_guard<std::mutex> lock(mutex);
    delays.clear();
    order.clear();
  }
  constexpr int kMessages = 400;
  for (int k = 0; k < kMessages; ++k)
  {
    geometry_msgs::Twist m;
    m.linear.x = k;
    m.angular.z = ros::WallTime::now().toSec();
    pub.publish(m);
    ros::WallDuration(0.005).sleep();
  }
  ros::WallDuration(0.5).sleep();
  std::lock_guard<std::mutex> lock(mutex);
  const double delivered = static_cast<double>(order.size()) / kMessages;
  // Loss 0.2: the delivered fraction within 4 binomial standard deviations (0.08) of 0.8.
  EXPECT_NEAR(delivered, 0.8, 4.0 * std::sqrt(0.8 * 0.2 / kMessages));
  double sum = 0.0;
  for (const double d : delays)
  {
    sum += d;
  }
  const double mean = sum / static_cast<double>(delays.size());
  std::cout << "link emulator: " << order.size() << " of " << kMessages << " delivered, mean delay " << mean * 1000
            << " ms" << std::endl;
  // 50 ms and the transport's own latency (two hops on the loopback, about 1 ms; more on a loaded machine).
  EXPECT_GT(mean, 0.048);
  EXPECT_LT(mean, 0.065);
  const std::set<int> unique(order.begin(), order.end());
  EXPECT_EQ(unique.size(), order.size()) << "a message was duplicated";
  int overtaken = 0;
  for (std::size_t k = 1; k < order.size(); ++k)
  {
    overtaken += order[k] < order[k - 1] ? 1 : 0;
  }
  // 5 ms between sends and 10 ms jitter: the difference of two jitters exceeds 5 ms a third of the time.
  EXPECT_GT(overtaken, 20) << "jitter did not reorder";
}

TEST(LinkEmulator, ADeclaredTypeIsAdvertisedBeforeTheFirstMessage)
{
  ros::NodeHandle nh;
  int received = 0;
  ros::Subscriber sub =
      nh.subscribe<PlatoonState>("/link_test/platoon", 10, [&](const PlatoonState::ConstPtr&) { ++received; });
  ASSERT_TRUE(waitFor([&] { return sub.getNumPublishers() > 0; }, 20.0))
      << "the typed link did not advertise /link_test/platoon at its start";
  ros::Publisher pub = nh.advertise<PlatoonState>("/link_test/platoon_sent", 10);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0; }, 20.0));
  PlatoonState state;
  state.sequence = 1;
  pub.publish(state);
  EXPECT_TRUE(waitFor([&] { return received == 1; }, 5.0)) << "no delay, no loss: the message must pass";
}

}  // namespace
}  // namespace formation_control

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_link_emulator");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
