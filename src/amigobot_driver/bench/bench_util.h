// Small statistics helper for the benchmarks.
#pragma once

#include <algorithm>
#include <cstdio>
#include <vector>

namespace amigobot_driver
{
namespace bench
{
inline void printLatency(const char* what, std::vector<double> samples_s)
{
  if (samples_s.empty())
  {
    std::printf("%-44s no samples\n", what);
    return;
  }
  std::sort(samples_s.begin(), samples_s.end());
  auto at = [&samples_s](double q) {
    return 1e6 * samples_s[std::min(samples_s.size() - 1, static_cast<size_t>(q * samples_s.size()))];
  };
  std::printf("%-44s n=%zu  median %.0f us  p95 %.0f us  max %.0f us\n", what, samples_s.size(), at(0.5), at(0.95),
              1e6 * samples_s.back());
}
}  // namespace bench
}  // namespace amigobot_driver
