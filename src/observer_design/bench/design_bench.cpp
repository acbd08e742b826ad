// design_bench: time of each design stage for chains of N robots (LQR + exact observers for all robots +
// closed-loop verification), single-threaded, and the whole design_formation process on the same spec (best
// of --runs runs of the real binary, which sits beside design_bench). Prints figures; never fails on time.
//
//   design_bench [--runs K] [--binary PATH] [--keep DIR] [N ...]
#include <observer_design/design_file.h>
#include <observer_design/pipeline.h>
#include <observer_design/report.h>

#include "../test/chain_spec.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace
{
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// design_formation in the directory of this executable (both are built into the same devel/lib folder).
std::string defaultBinary()
{
  char self[4096];
  const ssize_t length = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (length <= 0)
  {
    return "design_formation";
  }
  std::string path(self, length);
  return path.substr(0, path.find_last_of('/') + 1) + "design_formation";
}

/// Wall time of one run of `binary args...` with stdout and stderr discarded; < 0 if it did not exit with 0.
double timeProcess(const std::string& binary, const std::vector<std::string>& args)
{
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(binary.c_str()));
  for (const auto& a : args)
  {
    argv.push_back(const_cast<char*>(a.c_str()));
  }
  argv.push_back(nullptr);
  const auto start = Clock::now();
  const pid_t pid = fork();
  if (pid == 0)
  {
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    dup2(null, STDERR_FILENO);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid)
  {
    return -1.0;
  }
  const double seconds = secondsSince(start);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? seconds : -1.0;
}

/// Best wall time of `runs` runs of the whole process on `spec_text` (spec -o design --report report). The design
/// is moved to `keep_design` when that is not empty (formation_control's bench_design_load reads it).
double bestProcessTime(const std::string& binary, const std::string& spec_text, int runs,
                       const std::string& keep_design)
{
  char dir_template[] = "/tmp/design_bench.XXXXXX";
  const char* dir = mkdtemp(dir_template);
  if (dir == nullptr)
  {
    return -1.0;
  }
  const std::string spec = std::string(dir) + "/spec.yaml", design = std::string(dir) + "/design.yaml",
                    report = std::string(dir) + "/report.txt";
  std::ofstream(spec) << spec_text;
  double best = std::numeric_limits<double>::infinity();
  for (int run = 0; run < runs; ++run)
  {
    const double seconds = timeProcess(binary, {spec, "-o", design, "--report", report});
    if (seconds < 0.0)
    {
      best = -1.0;
      break;
    }
    best = std::min(best, seconds);
  }
  if (!keep_design.empty() && best >= 0.0 && std::rename(design.c_str(), keep_design.c_str()) != 0)
  {
    std::fprintf(stderr, "design_bench: cannot keep the design as %s\n", keep_design.c_str());
  }
  for (const auto& file : {spec, design, report})
  {
    std::remove(file.c_str());
  }
  rmdir(dir);
  return best;
}

}  // namespace

int main(int argc, char** argv)
{
  std::vector<int> sizes;
  int runs = 5;
  std::string binary = defaultBinary();
  std::string keep_dir;  ///< where the designs the binary wrote are kept, as chain<N>.design.yaml ("": nowhere)
  for (int a = 1; a < argc; ++a)
  {
    const std::string arg = argv[a];
    if (arg == "--runs" && a + 1 < argc)
    {
      runs = std::max(1, std::atoi(argv[++a]));
    }
    else if (arg == "--binary" && a + 1 < argc)
    {
      binary = argv[++a];
    }
    else if (arg == "--keep" && a + 1 < argc)
    {
      keep_dir = argv[++a];
    }
    else
    {
      sizes.push_back(std::atoi(argv[a]));
    }
  }
  if (sizes.empty())
  {
    sizes = {2, 5, 10, 20, 50, 100};
  }
  std::printf("design_bench: chains, a = 2 m/s, alpha = 0.2 m, beta = 0.5 m, LQR Q = I, R = I, observer auto\n");
  std::printf(
      "times in seconds, best of %d: in-process stages (single-threaded; design = their sum, d_file = the\n"
      "design file text), then the whole process %s (-1: it failed), which also counts start-up,\n"
      "reading the spec and writing the files\n",
      runs, binary.c_str());
  std::printf("%4s %4s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %7s %5s %5s %10s %9s\n", "N", "n", "parse",
              "model", "ranks", "zeros", "fixmode", "lqr", "observe", "verify", "design", "report", "d_file", "in_proc",
              "process", "exact", "max_p", "abscissa", "eig_match");
  for (int n_robots : sizes)
  {
    const std::string spec_text = observer_design::chainSpecText(n_robots);
    // Best of `runs` for every in-process figure too: the machines are shared, so the minimum is the figure
    // that other load disturbs least.
    double parse_seconds = std::numeric_limits<double>::infinity();
    double report_seconds = parse_seconds, design_file_seconds = parse_seconds;
    observer_design::SpecParseResult parsed;
    observer_design::DesignOutcome o;
    for (int run = 0; run < runs; ++run)
    {
      auto start = Clock::now();
      parsed = observer_design::parseSpecText(spec_text);
      parse_seconds = std::min(parse_seconds, secondsSince(start));
      if (!parsed.ok())
      {
        break;
      }
      observer_design::DesignOutcome outcome = observer_design::designFormation(parsed.spec);
      if (run == 0 || outcome.total_seconds < o.total_seconds)
      {
        o = std::move(outcome);
      }
      start = Clock::now();
      const std::string report = observer_design::fullReport(o);
      report_seconds = std::min(report_seconds, secondsSince(start));
      if (o.status == observer_design::DesignStatus::SUCCESS)
      {
        start = Clock::now();
        const std::string design_text = observer_design::writeDesign(o.design);
        design_file_seconds = std::min(design_file_seconds, secondsSince(start));
      }
    }
    if (!parsed.ok())
    {
      std::printf("%5d invalid spec: %s\n", n_robots, parsed.errorText().c_str());
      continue;
    }
    const bool ok = o.status == observer_design::DesignStatus::SUCCESS;
    if (!ok)
    {
      design_file_seconds = 0.0;
    }
    std::vector<double> t(7, 0.0);
    for (size_t s = 0; s < o.timings.size() && s < t.size(); ++s)
    {
      t[s] = o.timings[s].seconds;
    }
    const double process_seconds =
        bestProcessTime(binary, spec_text, runs,
                        keep_dir.empty() ? "" : keep_dir + "/chain" + std::to_string(n_robots) + ".design.yaml");
    int max_order = 0;
    for (const auto& rd : o.observers)
    {
      max_order = std::max(max_order, rd.result.observer.order);
    }
    std::printf(
        "%4d %4d %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %7.4f %5s %5d "
        "%10.4g %9.2g\n",
        n_robots, o.n, parse_seconds, t[0], t[1], t[2], t[3], t[4], t[5], t[6], o.total_seconds, report_seconds,
        design_file_seconds, parse_seconds + o.total_seconds + report_seconds + design_file_seconds, process_seconds,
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
