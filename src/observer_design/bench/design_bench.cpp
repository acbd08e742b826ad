// design_bench: time of each design stage for chains of N robots (LQR + exact observers for all robots +
// closed-loop verification), single-threaded. Prints figures; never fails on time.
#include <observer_design/pipeline.h>

#include "../test/chain_spec.h"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

int main(int argc, char** argv)
{
  std::vector<int> sizes = {2, 5, 10, 20, 50, 100};
  if (argc > 1)
  {
    sizes.clear();
    for (int a = 1; a < argc; ++a)
    {
      sizes.push_back(std::atoi(argv[a]));
    }
  }
  std::printf("design_bench: chains, a = 2 m/s, alpha = 0.2 m, beta = 0.5 m, LQR Q = I, R = I, observer auto\n");
  std::printf("times in seconds per stage (single-threaded)\n");
  std::printf("%4s %4s %8s %8s %8s %8s %8s %8s %8s %8s %5s %5s %10s %9s\n", "N", "n", "model", "ranks", "zeros",
              "fix_mode", "lqr", "observer", "verify", "total", "exact", "max_p", "abscissa", "eig_match");
  for (int n_robots : sizes)
  {
    const auto parsed = observer_design::parseSpecText(observer_design::chainSpecText(n_robots));
    if (!parsed.ok())
    {
      std::printf("%5d invalid spec: %s\n", n_robots, parsed.errorText().c_str());
      continue;
    }
    const observer_design::DesignOutcome o = observer_design::designFormation(parsed.spec);
    std::vector<double> t(7, 0.0);
    for (size_t s = 0; s < o.timings.size() && s < t.size(); ++s)
    {
      t[s] = o.timings[s].seconds;
    }
    int max_order = 0;
    for (const auto& rd : o.observers)
    {
      max_order = std::max(max_order, rd.result.observer.order);
    }
    const bool ok = o.status == observer_design::DesignStatus::SUCCESS;
    std::printf("%4d %4d %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %5s %5d %10.4g %9.2g\n", n_robots, o.n, t[0],
                t[1], t[2], t[3], t[4], t[5], t[6], o.total_seconds,
                ok ? (o.design.verification.exact ? "yes" : "no") : "FAIL", max_order, o.closed_loop.spectral_abscissa,
                o.exact_spectrum_distance);
    if (!ok)
    {
      std::printf("      reason: %s\n", o.reason.c_str());
    }
    std::fflush(stdout);
  }
  return 0;
}
