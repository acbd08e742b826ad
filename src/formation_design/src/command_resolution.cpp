#include "formation_design/command_resolution.h"

#include <algorithm>

namespace formation_design
{
long wholeSteps(double max, double step)
{
  return static_cast<long>(std::floor(std::max(0.0, max) / step + 1e-9));
}

long RemainderCarry::next(double value, long limit)
{
  limit = std::max(0L, limit);
  const int sign = value > 0.0 ? 1 : (value < 0.0 ? -1 : 0);
  if (!std::isfinite(value) || sign == 0)
  {
    reset();
    return 0;
  }
  if (sign != last_sign_)
  {
    carried_ = 0.0;  // a reversal starts afresh
  }
  last_sign_ = sign;
  const double wanted = value + (carry_ ? carried_ : 0.0);
  const auto limit_value = static_cast<double>(limit);
  if (std::abs(wanted) >= limit_value)
  {
    carried_ = 0.0;  // saturated: nothing to make up later
    return sign * limit;
  }
  long sent = std::lround(wanted);
  if (sent * sign < 0)
  {
    sent = 0;  // never the opposite way from the command (cannot happen while |carried| <= 0.5; kept as a guard)
  }
  carried_ = carry_ ? wanted - static_cast<double>(sent) : 0.0;
  return sent;
}

CommandQuantizer::CommandQuantizer(const CommandResolution& resolution)
  : resolution_(resolution), linear_(resolution.carry), angular_(resolution.carry)
{}

QuantizedCommand CommandQuantizer::next(double linear, double angular, double max_linear, double max_angular)
{
  if (!std::isfinite(linear) || !std::isfinite(angular))
  {
    linear = angular = 0.0;
  }
  QuantizedCommand q;
  q.linear_units = linear_.next(linear / resolution_.linear_step, wholeSteps(max_linear, resolution_.linear_step));
  q.angular_units =
      angular_.next(angular / resolution_.angular_step, wholeSteps(max_angular, resolution_.angular_step));
  q.linear = static_cast<double>(q.linear_units) * resolution_.linear_step;
  q.angular = static_cast<double>(q.angular_units) * resolution_.angular_step;
  return q;
}

void CommandQuantizer::reset()
{
  linear_.reset();
  angular_.reset();
}

}  // namespace formation_design
