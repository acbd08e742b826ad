// amigobot_driver/Driver nodelet: the same Driver class as amigobot_driver_node.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "amigobot_driver/ros/driver.h"

namespace amigobot_driver
{
class DriverNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    driver_ = std::make_unique<Driver>(getNodeHandle(), getPrivateNodeHandle());
    std::string error;
    if (!driver_->start(&error))
    {
      NODELET_FATAL_STREAM("amigobot_driver: not starting (the robot is left untouched):\n" << error);
      driver_.reset();
    }
  }

  std::unique_ptr<Driver> driver_;
};
}  // namespace amigobot_driver

PLUGINLIB_EXPORT_CLASS(amigobot_driver::DriverNodelet, nodelet::Nodelet)
