// Sync mode's protocol (docs/simulator.md, "Sync mode"): the simulator advances the world by one control period
// only when every node in the loop has answered the period before, and each node computes period k only from
// inputs it has all received. ROS-free: the shells (amigobot_sim, formation_control) carry answers as
// diagnostic_msgs/DiagnosticStatus (toStatus / fromStatus below) and count their own messages.
//
// Why counts: a node cannot tell from one input topic that another topic's message of the same period is still
// on its way (each topic is its own connection), and some messages carry no stamp (geometry_msgs/Twist). So every
// node says, with each answer, how many messages it has published on each of its loop topics since the start; a
// consumer computes period k once every producer has answered period k and it has received that many.
#ifndef FORMATION_DESIGN_SYNC_H
#define FORMATION_DESIGN_SYNC_H

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace formation_design
{
/// One node's answer for one period.
struct SyncAnswer
{
  std::string node;         ///< who answers (named in the simulator's timeout message)
  std::string robot;        ///< the robot it serves, "" for a team-wide node
  uint64_t period = 0;      ///< k: the answer is for period k, which ends (simulated) at stamp_ns
  int64_t stamp_ns = 0;     ///< [ns] t_k; the simulator's answer defines it, the others repeat it
  bool final = true;        ///< false: a first stage (a controller's demand before its safety layer's answer)
  int64_t compute_ns = -1;  ///< [ns] wall time the node spent computing the period (-1: not said); for benchmarks
  /// Output topic (or topic group, e.g. "/robot1/sonar") -> how many messages published on it since the start; for
  /// a topic whose messages carry an increasing id (a latched command), the newest id instead.
  std::vector<std::pair<std::string, uint64_t>> published;

  /// The count for `topic`, or false when the answer does not list it.
  bool count(const std::string& topic, uint64_t* value) const;
};

/// What one node waits for before it computes a period.
class SyncGate
{
public:
  /// A producer whose answers (on `source`, its answer topic) this node reads. lag 0: period k needs its answer for
  /// period k; lag 1: its answer for period k - 1 (its own output of period k depends on this node's: a controller's
  /// heartbeat to the broadcaster). final: only its final answer counts (the simulator waits for whole periods).
  /// stage: a node that computes a period in two stages (a controller: its demand, then, once its safety layer
  /// has answered, its observer) waits at stage 0 only for the producers of stage 0.
  void addProducer(const std::string& source, int lag = 0, bool final = false, int stage = 0);
  /// A topic whose messages this node counts; the key in its producers' answers.
  void addInput(const std::string& topic);

  /// An answer heard on `source` (ignored when `source` is not a producer, or older than the one kept).
  void onAnswer(const std::string& source, const SyncAnswer& answer);
  /// One message received on `topic` (an input).
  void onMessage(const std::string& topic);
  /// A message with an increasing id received on `topic` (the newest id counts, re-deliveries do not).
  void onMessageId(const std::string& topic, uint64_t id);

  /// True when period `k` may be computed. Otherwise `missing` (if given) says who or what is awaited, e.g.
  /// "/robot1/safety_layer/sync (robot1): answer for period 17 (last: 16)" or "/robot1/odom: 16 of 17 messages".
  bool ready(uint64_t k, std::string* missing = nullptr, int stage = 0) const;
  /// [ns] t_k as the producers' answers for period k say (the first one that has it), or -1.
  int64_t stampOf(uint64_t k) const;
  uint64_t received(const std::string& topic) const;
  std::size_t producerCount() const { return producers_.size(); }

private:
  struct Producer
  {
    int lag = 0;
    bool final = false;
    int stage = 0;
    bool heard = false;
    SyncAnswer last;  ///< the newest answer that counts
  };
  std::map<std::string, Producer> producers_;
  std::map<std::string, uint64_t> received_;
};

/// Encodes an answer as a diagnostic_msgs/DiagnosticStatus (templated so that this header needs no ROS): name the
/// node, hardware_id the robot, message "period K [partial]", values period, stamp_ns, final, compute_ns (when
/// known), then every topic.
template <class Status>
void toStatus(const SyncAnswer& answer, Status* status)
{
  using KeyValue = typename decltype(status->values)::value_type;
  status->level = 0;
  status->name = answer.node;
  status->hardware_id = answer.robot;
  status->message = "period " + std::to_string(answer.period) + (answer.final ? "" : " partial");
  status->values.clear();
  status->values.reserve(3 + answer.published.size());
  auto add = [status](const std::string& key, const std::string& value) {
    KeyValue kv;
    kv.key = key;
    kv.value = value;
    status->values.push_back(kv);
  };
  add("period", std::to_string(answer.period));
  add("stamp_ns", std::to_string(answer.stamp_ns));
  add("final", answer.final ? "1" : "0");
  if (answer.compute_ns >= 0)
  {
    add("compute_ns", std::to_string(answer.compute_ns));
  }
  for (const auto& entry : answer.published)
  {
    add(entry.first, std::to_string(entry.second));
  }
}

/// Decodes toStatus' encoding; false (with `error`) for anything else.
bool parseSyncValues(const std::vector<std::pair<std::string, std::string>>& values, SyncAnswer* answer,
                     std::string* error);

template <class Status>
bool fromStatus(const Status& status, SyncAnswer* answer, std::string* error)
{
  std::vector<std::pair<std::string, std::string>> values;
  values.reserve(status.values.size());
  for (const auto& kv : status.values)
  {
    values.emplace_back(kv.key, kv.value);
  }
  answer->node = status.name;
  answer->robot = status.hardware_id;
  return parseSyncValues(values, answer, error);
}

}  // namespace formation_design

#endif  // FORMATION_DESIGN_SYNC_H
