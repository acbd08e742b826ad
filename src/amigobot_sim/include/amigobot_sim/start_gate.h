// Start-paused mode: the clock is held at 0 until the nodes the run needs are listening. Readiness is expressed as
// minimum numbers of connected subscribers per topic; this file holds the ROS-free part (which topics, how many,
// when to report, when to give up). The ROS shell counts the subscribers.
#ifndef AMIGOBOT_SIM_START_GATE_H
#define AMIGOBOT_SIM_START_GATE_H

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace amigobot_sim
{
/// Minimum subscribers of a topic that is not per robot: `fixed` + `per_robot` x the number of robots (e.g. the
/// broadcast, which every robot's controller subscribes to).
struct SubscriberCount
{
  int fixed{0};
  int per_robot{0};
};

struct StartGateOptions
{
  bool start_paused{false};
  double start_timeout{0.0};  ///< wall s to wait before giving up; 0 = wait forever
  double report_period{2.0};  ///< wall s between "still waiting for ..." reports
  /// Topic relative to each robot's namespace (e.g. "odom") -> minimum connected subscribers on every robot's.
  std::map<std::string, int> robot_topics;
  /// Topic (as given: relative names are in the simulator's namespace) -> minimum connected subscribers.
  std::map<std::string, SubscriberCount> topics;
};

/// One topic that needs `minimum` connected subscribers before the clock starts.
struct SubscriberRequirement
{
  std::string topic;
  int minimum{0};
};

/// The concrete requirements for these robots: every robot's topics (named "<robot>/<topic>") in robot order,
/// then the other topics; requirements of 0 subscribers are left out. The shell passes the robots that are not
/// failed: a failed robot publishes nothing, and per_robot counts only the others.
std::vector<SubscriberRequirement> expandRequirements(const StartGateOptions& options,
                                                      const std::vector<std::string>& robots);

/// "robot1/odom 0 of 1, /platoon/state 2 of 4": the requirements not met by `counts` (one per requirement).
std::string describeMissing(const std::vector<SubscriberRequirement>& requirements, const std::vector<int>& counts);

/// Decides, from the subscriber counts polled over (wall) time, whether to start, keep waiting or give up.
class StartGate
{
public:
  enum class Verdict
  {
    WAIT,
    START,
    GIVE_UP
  };

  StartGate(std::vector<SubscriberRequirement> requirements, double timeout, double report_period);

  /// `elapsed`: wall s since waiting began; `counts`: connected subscribers, one per requirement. On WAIT,
  /// `report` is set to a "still waiting" line when one is due (every report_period) and cleared otherwise; on
  /// GIVE_UP it says what was missing.
  Verdict update(double elapsed, const std::vector<int>& counts, std::string& report);

  const std::vector<SubscriberRequirement>& requirements() const { return requirements_; }
  /// Replaces the requirements (e.g. without a robot failed while the clock is held: docs/simulator.md); the
  /// timeout and the report schedule keep running from when waiting began.
  void setRequirements(std::vector<SubscriberRequirement> requirements) { requirements_ = std::move(requirements); }

private:
  std::vector<SubscriberRequirement> requirements_;
  double timeout_;
  double report_period_;
  double next_report_;
};

}  // namespace amigobot_sim

#endif  // AMIGOBOT_SIM_START_GATE_H
