// A seeded model of a lossy wireless link (docs/link_emulator.md), ROS-free: for every message offered at its send
// time it decides whether the message arrives and when. The link emulator nodelet (ros/link_emulator.h) only
// queues the messages and republishes them at the times decided here.
//
// Per message, in this order, from one std::mt19937_64 seeded with `seed` (the same draws for every message, lost or
// not, so the fate of message k depends only on the seed and k, never on what happened to the others):
//   1. outage: a message sent inside an outage [start, start + duration) is dropped;
//   2. loss: dropped with probability `loss` (independent Bernoulli draws);
//   3. delay: `delay + jitter * N(0, 1)`, truncated at 0 (a normal jitter; the truncation shifts the mean by less
//      than 0.1 % of the jitter while delay >= 2.5 jitter);
//   4. reordering: with probability `reorder` the message is held `reorder_delay` longer, so later ones overtake it.
// Jitter alone also reorders: a message delayed more than the send interval plus the next one's delay arrives after
// the next one. The link never duplicates a message.
#ifndef FORMATION_CONTROL_LINK_MODEL_H
#define FORMATION_CONTROL_LINK_MODEL_H

#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace formation_control
{
/// A period in which the link delivers nothing.
struct LinkOutage
{
  double start = 0.0;     ///< [s] on the link's clock, see LinkParameters::outages_absolute
  double duration = 0.0;  ///< [s], > 0
};

struct LinkParameters
{
  double delay = 0.0;          ///< mean one-way delay [s], >= 0
  double jitter = 0.0;         ///< standard deviation [s] of the normal jitter added to the delay, >= 0
  double loss = 0.0;           ///< probability in [0, 1] that a message is lost
  double reorder = 0.0;        ///< probability in [0, 1] that a message is held back by reorder_delay
  double reorder_delay = 0.0;  ///< [s], >= 0; extra delay of a held-back message
  /// Outage periods, in any order, possibly overlapping.
  std::vector<LinkOutage> outages;
  /// false: an outage's start is relative to the send time of the first message the link sees (so an outage is
  /// placed in a run without knowing when its first message comes); true: absolute times on the link's clock.
  bool outages_absolute = false;
  uint64_t seed = 1;
};

/// Thrown for parameters that break a rule; the message names each parameter, its value and the rule.
class LinkParameterError : public std::invalid_argument
{
public:
  using std::invalid_argument::invalid_argument;
};

/// Every rule `parameters` breaks, one a line ("link parameter jitter = -1 is invalid: must be >= 0"); empty if none.
std::string findLinkParameterProblems(const LinkParameters& parameters);

/// What the link does with one message.
struct LinkFate
{
  enum class Outcome
  {
    DELIVERED,
    LOST,    ///< the Bernoulli loss
    OUTAGE,  ///< sent inside an outage
  };
  Outcome outcome = Outcome::DELIVERED;
  double delivery_time = 0.0;  ///< delivered: send time + delay [s]
  bool held_back = false;      ///< delivered: the explicit reordering added reorder_delay
  bool delivered() const { return outcome == Outcome::DELIVERED; }
};

/// Counts of what the link did so far.
struct LinkCounters
{
  uint64_t offered = 0;
  uint64_t delivered = 0;
  uint64_t lost = 0;
  uint64_t outage = 0;
  uint64_t held_back = 0;
};

class LinkModel
{
public:
  /// Throws LinkParameterError listing every broken rule.
  explicit LinkModel(const LinkParameters& parameters);

  /// The fate of a message sent at `send_time` [s] (finite; the link's clock, e.g. ROS time).
  LinkFate offer(double send_time);

  /// True if `time` [s] lies in an outage (for the relative form, only once the first message set the origin).
  bool inOutage(double time) const;

  const LinkParameters& parameters() const { return parameters_; }
  const LinkCounters& counters() const { return counters_; }

private:
  LinkParameters parameters_;
  std::mt19937_64 random_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool have_origin_ = false;
  double origin_ = 0.0;  ///< the time outage starts are counted from
  LinkCounters counters_;
};

}  // namespace formation_control

#endif  // FORMATION_CONTROL_LINK_MODEL_H
