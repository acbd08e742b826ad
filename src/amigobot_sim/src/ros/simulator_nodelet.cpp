// Nodelet form: amigobot_sim/Simulator. Refuses to start (ROS_FATAL, nothing advertised) on bad parameters.
#include <memory>
#include <string>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "amigobot_sim/ros/simulator_ros.h"

namespace amigobot_sim
{
class SimulatorNodelet : public nodelet::Nodelet
{
public:
  ~SimulatorNodelet() override
  {
    if (simulator_)
    {
      simulator_->stop();
    }
  }

private:
  void onInit() override
  {
    auto simulator = std::make_unique<SimulatorRos>(getNodeHandle(), getPrivateNodeHandle());
    std::string error;
    if (!simulator->init(error))
    {
      NODELET_FATAL("amigobot_sim: %s; the simulator is not started", error.c_str());
      return;
    }
    simulator->exitOnFailure();
    simulator_ = std::move(simulator);
    simulator_->start();
  }

  std::unique_ptr<SimulatorRos> simulator_;
};
}  // namespace amigobot_sim

PLUGINLIB_EXPORT_CLASS(amigobot_sim::SimulatorNodelet, nodelet::Nodelet)
