// Shared by formation_control's ROS tests: waiting on the simulator's clock.
#ifndef FORMATION_CONTROL_TEST_SIM_CLOCK_H
#define FORMATION_CONTROL_TEST_SIM_CLOCK_H

#include <ros/ros.h>

namespace formation_control
{
/// Sleeps (an AsyncSpinner delivers the callbacks) until sim time reaches `until` [s]; false if the clock stops
/// advancing for `stall_seconds` of wall time (the simulator died or never started).
inline bool runUntilSimTime(double until, double stall_seconds = 30.0)
{
  ros::WallTime last_progress = ros::WallTime::now();
  double last_t = ros::Time::now().toSec();
  while (ros::ok() && ros::Time::now().toSec() < until)
  {
    ros::WallDuration(0.01).sleep();
    const double t = ros::Time::now().toSec();
    if (t > last_t)
    {
      last_t = t;
      last_progress = ros::WallTime::now();
    }
    else if ((ros::WallTime::now() - last_progress).toSec() > stall_seconds)
    {
      return false;
    }
  }
  return true;
}

}  // namespace formation_control

#endif  // FORMATION_CONTROL_TEST_SIM_CLOCK_H
