// redesign_bench: latency of one online redesign (reduce + design + verify + serialise) for N remaining robots:
// a chain spec of N + 1 robots (the same generator as observer_design's design_bench: a line across the path,
// a = 2 m/s, alpha = 0.2 m, beta = 0.5 m, LQR Q = I, R = I, observer auto) loses its middle robot. Best of
// --runs runs per N, single-threaded, with the stage breakdown. Prints figures; never fails on time.
//
//   redesign_bench [--runs K] [--read-back] [--rank-test-robots M] [N ...]      (default N = 3 5 10 20 50)
//
// --rank-test-robots M: the fixed-mode check's exhaustive rank test up to M robots, random gains beyond
// (observer_design::DesignOptions::max_rank_test_robots; design_formation uses 12, and so does the default here).
#include <formation_supervisor/redesign.h>

#include <formation_control/broadcast_tracker.h>
#include <formation_control/observer_controller.h>
#include <formation_control/platoon_broadcast.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace
{
/// The text of a generated chain spec for N robots (as observer_design/test/chain_spec.h writes it).
std::string chainSpecText(int num_robots)
{
  std::string robots;
  std::string offsets;
  for (int i = 0; i < num_robots; ++i)
  {
    robots += (i ? ", " : "") + std::string("robot") + std::to_string(i + 1);
    offsets += (i ? ", [0.0, " : "[0.0, ") + std::to_string(1.0 * i) + "]";
  }
  return "name: chain" + std::to_string(num_robots) + "\nrobots: [" + robots +
         "]\nnominal_speed: 2.0\nplatoon_functions: {tree: chain, alpha: 0.2, beta: 0.5}\nshapes:\n  line: [" +
         offsets + "]\ncontroller: {method: lqr, q: 1.0, r: [1.0, 1.0]}\nobserver: {method: auto}\n";
}

/// Seconds since `start`.
double since(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The runtime's side of a switch to `reduced` (text `yaml`) from the team's design `full`, best of `runs` [s]:
/// the broadcaster (parse the file's header, switch the encoder, encode the first broadcast) and one controller (its
/// robot's block parsed and validated, the controller built, its first step), on poses in the line.
struct SwitchTimes
{
  double broadcaster = std::numeric_limits<double>::infinity();
  double controller = std::numeric_limits<double>::infinity();
  double megabytes = 0.0;
};
SwitchTimes switchTimes(const formation_design::Design& full, const formation_supervisor::RedesignResult& reduced,
                        int runs)
{
  using namespace formation_control;
  SwitchTimes times;
  times.megabytes = static_cast<double>(reduced.design_yaml.size()) / 1e6;
  std::vector<Pose2D> team_poses, poses;
  for (int i = 0; i < full.robotCount(); ++i)
  {
    team_poses.push_back(Pose2D{0.0, 1.0 * i, 0.0});
    if (reduced.design.robotIndex(full.robots[static_cast<std::size_t>(i)]) >= 0)
    {
      poses.push_back(team_poses.back());
    }
  }
  const std::string robot = reduced.robots.front();
  for (int run = 0; run < runs; ++run)
  {
    PlatoonBroadcastEncoder encoder(full, initialFormationState(full, full.shapes.front().name, 0.0, 0.0));
    encoder.encode(1.0, team_poses, nullptr);
    auto start = std::chrono::steady_clock::now();
    Design design;
    std::string error;
    if (!parseDesign(reduced.design_yaml, &design, &error, ReadOptions::headerOnly()))
    {
      std::printf("parse failed: %s\n", error.c_str());
      return times;
    }
    encoder.switchDesign(design, 1);
    const PlatoonBroadcast broadcast = encoder.encode(1.05, poses, nullptr);
    times.broadcaster = std::min(times.broadcaster, since(start));

    start = std::chrono::steady_clock::now();
    DesignSwitch design_switch(robot);
    if (!design_switch.offer(1, reduced.robots, reduced.design_yaml).empty())
    {
      return times;
    }
    const DesignSwitch::Step step = design_switch.onBroadcast(1);
    ObserverController controller(*step.design, step.design->robotIndex(robot));
    BroadcastTracker tracker(*step.design, 0.05, 0.3);
    tracker.offer(broadcast, 1.05);
    controller.step(observerMeasurement(broadcast, 0, broadcast.theta_bar[0]), 0.05);
    times.controller = std::min(times.controller, since(start));
  }
  return times;
}

/// Goal of the issue (12, section 3) for the redesign latency [s].
double goalSeconds(int n)
{
  return n <= 20 ? 0.05 : 0.5;
}

}  // namespace

int main(int argc, char** argv)
{
  std::vector<int> sizes;
  int runs = 5;
  formation_supervisor::RedesignOptions options;
  for (int a = 1; a < argc; ++a)
  {
    const std::string arg = argv[a];
    if (arg == "--runs" && a + 1 < argc)
    {
      runs = std::max(1, std::atoi(argv[++a]));
    }
    else if (arg == "--rank-test-robots" && a + 1 < argc)
    {
      options.design.max_rank_test_robots = std::atoi(argv[++a]);
    }
    else if (arg == "--read-back")
    {
      options.read_back = true;
    }
    else
    {
      sizes.push_back(std::max(1, std::atoi(argv[a])));
    }
  }
  if (sizes.empty())
  {
    sizes = {3, 5, 10, 20, 50};
  }
  std::printf(
      "redesign_bench: chain of N + 1 robots loses its middle robot; best of %d runs [s]%s; fixed modes by "
      "the exhaustive rank test up to N = %d\n",
      runs, options.read_back ? " (with read-back)" : "", options.design.max_rank_test_robots);
  std::printf("%4s %4s %8s | %8s %8s %8s %8s %8s %8s %8s | %8s %8s %8s %8s %6s %s\n", "N", "n", "reduce", "model",
              "ranks", "zeros", "fixed", "ctrl", "observ", "verif", "design", "verify", "serial", "TOTAL", "goal", "");
  std::vector<std::pair<int, double>> cached_seconds;
  std::vector<std::pair<int, SwitchTimes>> switch_seconds;
  std::vector<double> fresh_seconds;
  for (const int n_robots : sizes)
  {
    const observer_design::SpecParseResult parsed = observer_design::parseSpecText(chainSpecText(n_robots + 1));
    if (!parsed.ok())
    {
      std::printf("%4d invalid spec: %s\n", n_robots, parsed.errorText().c_str());
      continue;
    }
    std::vector<std::string> active = parsed.spec.robots;
    active.erase(active.begin() + (n_robots + 1) / 2);
    formation_supervisor::RedesignResult best;
    best.timings.total = std::numeric_limits<double>::infinity();
    std::string error;
    for (int run = 0; run < runs; ++run)
    {
      formation_supervisor::RedesignResult r = formation_supervisor::redesignFor(parsed.spec, active, run + 1, options);
      if (!r.ok())
      {
        error = r.error;
        break;
      }
      if (r.timings.total < best.timings.total)
      {
        best = std::move(r);
      }
    }
    if (!error.empty())
    {
      std::printf("%4d redesign failed: %s\n", n_robots, error.c_str());
      continue;
    }
    std::map<std::string, double> stage;
    for (const auto& s : best.timings.stages)
    {
      stage[s.stage] = s.seconds;
    }
    // The same set precomputed (Redesigner::precompute): what remains is numbering and writing.
    formation_supervisor::Redesigner redesigner(parsed.spec, options);
    redesigner.precompute(active, options.rule);
    double cached = std::numeric_limits<double>::infinity();
    for (int run = 0; run < runs; ++run)
    {
      cached = std::min(cached, redesigner.redesign(active).timings.total);
    }
    cached_seconds.emplace_back(n_robots, cached);
    const formation_supervisor::RedesignResult full =
        formation_supervisor::redesignFor(parsed.spec, parsed.spec.robots, 1, options);
    // (infinite when the team's own design fails: printed as such, in the same row as its N)
    switch_seconds.emplace_back(n_robots, full.ok() ? switchTimes(full.design, best, runs) : SwitchTimes());
    const auto& t = best.timings;
    fresh_seconds.push_back(t.total);
    const double goal = goalSeconds(n_robots);
    std::printf("%4d %4d %8.5f | %8.5f %8.5f %8.5f %8.5f %8.5f %8.5f %8.5f | %8.5f %8.5f %8.5f %8.5f %6.3f %s\n",
                n_robots, best.design.stateCount(), t.reduce, stage["model"], stage["ranks"], stage["zeros"],
                stage["fixed_modes"], stage["controller"], stage["observers"], stage["verification"], t.design,
                t.verify, t.serialise + t.read_back, t.total, goal, t.total <= goal ? "ok" : "MISSED");
  }
  std::printf(
      "columns: reduce = reduceSpec; model..verif = designFormation's stages; design = designFormation in all; "
      "verify = the acceptance re-check; serial = writeDesign%s; TOTAL = all of it\n",
      options.read_back ? " + parseDesign" : "");
  std::printf("precomputed (Redesigner::precompute, then redesign: lookup + number + writeDesign), best of %d [s]:\n",
              runs);
  for (const auto& c : cached_seconds)
  {
    std::printf("%4d %8.5f\n", c.first, c.second);
  }
  // Detection to the new design running on every robot: the redesign (precomputed: a look-up), then in parallel the
  // broadcaster's part (it broadcasts the new design at once) and every controller's (validated on arrival, then its
  // first step on that broadcast). The transport of the update (its size printed) is not timed.
  std::printf(
      "the runtime's side of the switch, best of %d [s]; end-to-end = redesign + max(broadcaster, "
      "controller):\n",
      runs);
  std::printf("%4s %8s %11s %10s %10s %12s %12s %6s %s\n", "N", "update", "broadcaster", "controller", "redesign",
              "end-to-end", "precomputed", "goal", "");
  for (std::size_t k = 0; k < switch_seconds.size(); ++k)
  {
    const int n = switch_seconds[k].first;
    const SwitchTimes& st = switch_seconds[k].second;
    const double runtime = std::max(st.broadcaster, st.controller);
    const double fresh = fresh_seconds[k] + runtime;
    const double precomputed = cached_seconds[k].second + runtime;
    const double goal = goalSeconds(n);
    std::printf("%4d %6.2fMB %11.5f %10.5f %10.5f %12.5f %12.5f %6.3f %s\n", n, st.megabytes, st.broadcaster,
                st.controller, fresh_seconds[k], fresh, precomputed, goal,
                fresh <= goal ? "ok" : (precomputed <= goal ? "ok precomputed" : "MISSED"));
  }
  return 0;
}
