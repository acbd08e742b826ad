#include "formation_design/sync.h"

#include <algorithm>
#include <stdexcept>

namespace formation_design
{
namespace
{
bool parseUnsigned(const std::string& text, uint64_t* value)
{
  if (text.empty() || text.size() > 20 ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
  {
    return false;
  }
  try
  {
    *value = std::stoull(text);
  }
  catch (const std::exception&)
  {
    return false;  // out of range
  }
  return true;
}
}  // namespace

bool SyncAnswer::count(const std::string& topic, uint64_t* value) const
{
  for (const auto& entry : published)
  {
    if (entry.first == topic)
    {
      *value = entry.second;
      return true;
    }
  }
  return false;
}

void SyncGate::addProducer(const std::string& source, int lag, bool final, int stage)
{
  if (lag < 0 || lag > 1)
  {
    throw std::invalid_argument("SyncGate::addProducer: lag must be 0 or 1, got " + std::to_string(lag));
  }
  Producer& producer = producers_[source];
  producer.lag = lag;
  producer.final = final;
  producer.stage = stage;
}

void SyncGate::addInput(const std::string& topic)
{
  received_.emplace(topic, 0);
}

void SyncGate::onAnswer(const std::string& source, const SyncAnswer& answer)
{
  const auto it = producers_.find(source);
  if (it == producers_.end())
  {
    return;
  }
  Producer& producer = it->second;
  if (producer.final && !answer.final)
  {
    return;
  }
  // A latched re-delivery (or a reordered one) must not take a producer back: the newest answer stays.
  if (producer.heard && (answer.period < producer.last.period ||
                         (answer.period == producer.last.period && producer.last.final && !answer.final)))
  {
    return;
  }
  producer.heard = true;
  producer.last = answer;
}

void SyncGate::onMessage(const std::string& topic)
{
  const auto it = received_.find(topic);
  if (it != received_.end())
  {
    ++it->second;
  }
}

void SyncGate::onMessageId(const std::string& topic, uint64_t id)
{
  const auto it = received_.find(topic);
  if (it != received_.end())
  {
    it->second = std::max(it->second, id);
  }
}

uint64_t SyncGate::received(const std::string& topic) const
{
  const auto it = received_.find(topic);
  return it == received_.end() ? 0 : it->second;
}

bool SyncGate::ready(uint64_t k, std::string* missing, int stage) const
{
  for (const auto& entry : producers_)
  {
    const Producer& producer = entry.second;
    if (producer.stage > stage || (producer.lag == 1 && k == 0))
    {
      continue;  // nothing before the first period
    }
    const uint64_t needed = k - static_cast<uint64_t>(producer.lag);
    if (!producer.heard || producer.last.period < needed || (producer.final && !producer.last.final))
    {
      if (missing)
      {
        *missing = entry.first + (producer.last.robot.empty() ? "" : " (" + producer.last.robot + ")") +
                   ": answer for period " + std::to_string(needed) +
                   (producer.heard ? " (last: " + std::to_string(producer.last.period) +
                                         (producer.last.final ? "" : " partial") + ")" :
                                     " (none yet)");
      }
      return false;
    }
    for (const auto& input : received_)
    {
      uint64_t promised = 0;
      if (producer.last.count(input.first, &promised) && input.second < promised)
      {
        if (missing)
        {
          *missing = input.first + ": " + std::to_string(input.second) + " of " + std::to_string(promised) +
                     " messages (announced by " + entry.first + " for period " + std::to_string(producer.last.period) +
                     ")";
        }
        return false;
      }
    }
  }
  return true;
}

int64_t SyncGate::stampOf(uint64_t k) const
{
  for (const auto& entry : producers_)
  {
    if (entry.second.heard && entry.second.last.period == k)
    {
      return entry.second.last.stamp_ns;
    }
  }
  return -1;
}

bool parseSyncValues(const std::vector<std::pair<std::string, std::string>>& values, SyncAnswer* answer,
                     std::string* error)
{
  answer->published.clear();
  answer->compute_ns = -1;
  bool have_period = false, have_stamp = false, have_final = false;
  for (const auto& kv : values)
  {
    uint64_t value = 0;
    if (!parseUnsigned(kv.second, &value))
    {
      *error = "value of '" + kv.first + "' is not a count: '" + kv.second + "'";
      return false;
    }
    if (kv.first == "period")
    {
      answer->period = value;
      have_period = true;
    }
    else if (kv.first == "stamp_ns")
    {
      answer->stamp_ns = static_cast<int64_t>(value);
      have_stamp = true;
    }
    else if (kv.first == "final")
    {
      answer->final = value != 0;
      have_final = true;
    }
    else if (kv.first == "compute_ns")
    {
      answer->compute_ns = static_cast<int64_t>(value);
    }
    else
    {
      answer->published.emplace_back(kv.first, value);
    }
  }
  if (!have_period || !have_stamp || !have_final)
  {
    *error = "a sync answer needs the values period, stamp_ns and final";
    return false;
  }
  return true;
}

}  // namespace formation_design
