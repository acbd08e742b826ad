// Everything the ROS shell is configured with, as plain values, and their range rules: the shell reads the
// parameters (type errors are its job), validate() here judges the values, so the rules are testable without a
// roscore (as amigobot_driver's ClientOptions::validate).
#ifndef AMIGOBOT_SIM_SIM_OPTIONS_H
#define AMIGOBOT_SIM_SIM_OPTIONS_H

#include <string>
#include <vector>

#include "amigobot_sim/simulator.h"
#include "amigobot_sim/start_gate.h"

namespace amigobot_sim
{
struct SimOptions
{
  SimulatorConfig simulator;
  std::vector<RobotSpec> robots;
  std::string world_file;   ///< empty: no obstacles
  double rate_factor{1.0};  ///< 1 real time, k times faster, 0 as fast as possible
  bool lockstep{false};     ///< advance only through the ~step service
  /// Sync mode (docs/simulator.md): advance one period only when every node of sync_nodes has answered the last.
  bool sync{false};
  double sync_period{0.05};   ///< [s] of simulated time per period (the control period); a whole number of steps
  double sync_timeout{10.0};  ///< [s] wall time to wait for one period's answers before giving up (exit 1)
  /// Answer topics that must answer every period; "{robot}" in one stands for each robot of the world.
  std::vector<std::string> sync_nodes;
  /// The robots' command path (SimulatorConfig::command_model): "protocol" as a driver and the firmware execute a
  /// cmd_vel, "ideal" exactly.
  std::string command_model{"ideal"};
  bool command_carry{true};              ///< the driver's remainder carrying (off: plain rounding, for comparison)
  double firmware_latency{0.1};          ///< [s] one SIP cycle
  double firmware_trans_accel{0.3};      ///< [m/s^2] CONFIG transAccel
  double firmware_rot_accel_deg{100.0};  ///< [deg/s^2] CONFIG rotAccel
  double publish_rate{50.0};             ///< odom/tf/ground_truth [Hz of simulated time]
  double seed{1.0};                      ///< read as a number; must be an integer >= 0 (copied to simulator.seed)
  double sonar_beam_width_deg{30.0};
  double sonar_ray_spacing_deg{1.0};
  std::string map_frame{"map"};
  StartGateOptions start;

  /// Empty if valid; otherwise one line per problem, "<parameter> = <value> is invalid: <rule>" (parameter names
  /// as the shell's private parameters). Includes the simulator's own rules (validate(SimulatorConfig)) on the
  /// configuration that applyDerived() would produce.
  std::string validate() const;
  /// Copies the derived values into `simulator` (seed, sonar angles in rad, command model); call after validate()
  /// passed.
  void applyDerived();
  /// Physics steps between odom/tf/ground_truth messages, and between diagnostics (1 Hz simulated).
  uint64_t publishEvery() const;
  uint64_t diagnosticsEvery() const;
  /// Physics steps per sync period.
  uint64_t stepsPerPeriod() const;
  /// sync_nodes with "{robot}" expanded for each of `robots`, in order, duplicates dropped.
  std::vector<std::string> expandSyncNodes(const std::vector<std::string>& robots) const;
};

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_SIM_OPTIONS_H
