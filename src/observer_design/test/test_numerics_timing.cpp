// Timing printout for the numerics on N-robot chains (not a test: it prints figures and never fails on time).
// Usage: test_numerics_timing [N ...]   (default 5 10 20 50 100)
#include "observer_design/numerics.h"
#include "test_numerics_models.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

namespace
{
using namespace observer_design;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double cpuSecondsSince(std::clock_t start)
{
  return static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
}

void timeChain(int robots)
{
  const std::clock_t cpu_start = std::clock();
  const test_models::Plant plant = test_models::chainPlant(robots);
  const Matrix b = plant.B_all();
  const Eigen::Index n = plant.A.rows();
  Clock::time_point start = Clock::now();
  const FeedbackResult lqr = solveLqr(plant.A, b, Matrix::Identity(n, n), Matrix::Identity(b.cols(), b.cols()));
  const double t_lqr = secondsSince(start);
  if (!lqr.ok)
  {
    std::printf("N=%d: LQR failed: %s\n", robots, lqr.message.c_str());
    return;
  }
  start = Clock::now();
  const std::vector<ObserverResult> observers = synthesizePolewiseAll(plant.A, plant.B, plant.C, lqr.F, {});
  const double t_all = secondsSince(start);
  start = Clock::now();
  const ObserverResult single = synthesizePolewise(plant.problem(static_cast<size_t>(robots / 2), lqr.F), {});
  const double t_single = secondsSince(start);
  int max_order = 0;
  bool all_exact = single.exact;
  double worst_residual = 0.0;
  std::vector<FunctionalObserver> realised;
  for (const ObserverResult& result : observers)
  {
    all_exact = all_exact && result.exact;
    max_order = std::max(max_order, result.observer.order);
    worst_residual = std::max(
        {worst_residual, result.residuals.residual_20, result.residuals.residual_21, result.residuals.residual_22});
    realised.push_back(result.observer);
  }
  start = Clock::now();
  const ClosedLoop loop = closedLoop(plant.A, plant.B, plant.C, realised);
  const double t_loop = secondsSince(start);
  start = Clock::now();
  const double distance =
      loop.ok ? spectrumDistance(loop.eigenvalues, test_models::expectedClosedLoop(plant, lqr.F, realised)) : -1.0;
  const double t_match = secondsSince(start);
  std::printf(
      "N=%3d n=%3ld | LQR %7.3f s | observers (all, shared) %7.3f s (%.4f s/robot) | one robot alone %7.4f s | "
      "closed loop eig (%ld) %7.3f s | matching %6.3f s | total %7.3f s | exact=%d max p_i=%d worst residual %.1e "
      "| spectrum error %.1e | abscissa %.3f | process CPU %.3f s\n",
      robots, static_cast<long>(n), t_lqr, t_all, t_all / robots, t_single, static_cast<long>(loop.M.rows()), t_loop,
      t_match, t_lqr + t_all + t_loop + t_match, all_exact ? 1 : 0, max_order, worst_residual, distance,
      loop.spectral_abscissa, cpuSecondsSince(cpu_start));
  start = Clock::now();
  const int rank = controllabilityRank(plant.A, b);
  const double t_rank = secondsSince(start);
  start = Clock::now();
  const FixedModesResult fixed = computeDecentralizedFixedModes(plant.A, plant.B, plant.C);
  const double t_fixed = secondsSince(start);
  std::printf("       checks: controllability rank %d of %ld in %.3f s | fixed modes: %ld found in %.3f s (%s)\n", rank,
              static_cast<long>(n), t_rank, static_cast<long>(fixed.fixed_modes.size()), t_fixed,
              fixed.message.c_str());
  std::fflush(stdout);
}
}  // namespace

int main(int argc, char** argv)
{
  std::vector<int> sizes;
  for (int k = 1; k < argc; ++k)
  {
    sizes.push_back(std::atoi(argv[k]));
  }
  if (sizes.empty())
  {
    sizes = {5, 10, 20, 50, 100};
  }
  for (int robots : sizes)
  {
    if (robots >= 2)
    {
      timeChain(robots);
    }
  }
  return 0;
}
