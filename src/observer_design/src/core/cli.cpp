#include <observer_design/cli.h>

#include <observer_design/design_file.h>
#include <observer_design/pipeline.h>
#include <observer_design/report.h>
#include <observer_design/spec.h>

#include <exception>

namespace observer_design
{
std::string designFormationUsage()
{
  return R"(Usage:
  design_formation SPEC.yaml -o DESIGN.yaml [--report REPORT.txt]
  design_formation --check-observers OBSERVERS.yaml SPEC.yaml [--report REPORT.txt] [-o DESIGN.yaml]
  design_formation --help

Designs the global state feedback u = F S and one decentralised functional observer per robot for the
formation spec SPEC.yaml (docs/spec_format.md) and writes the design file (docs/design_file.md).

Options:
  -o FILE            write the design to FILE (atomically: a temporary file in the same directory, then
                     rename); "-o -" writes it to stdout and nothing else goes to stdout.
  --report FILE      write the human report to FILE instead of stderr.
  --check-observers OBSERVERS.yaml
                     check given (e.g. published) observers, a map robot -> {L, G, K, W[, E]}, against
                     (20)-(22) for SPEC's model and F: residuals in the stated ordering, the closed loop, a
                     search over the orderings of S and y for a consistent reading, and single-entry
                     corrections of K. The report goes to stdout (or --report FILE). Same as the spec's
                     observer: {method: given, file: OBSERVERS.yaml}.
  -h, --help         this text.

Nothing is written to the design file, and nothing to stdout, unless the design succeeds: its closed loop
(plant plus all observers) must be stable. On failure the reason and the report go to stderr.

Exit codes:
  0  success (design written; with --check-observers: the given observers are consistent and stable)
  1  usage error (bad command line)
  2  invalid spec: malformed YAML, a missing or unknown key, a wrong size, NaN/Inf, a non-spanning tree,
     duplicate robot names, nominal_speed <= 0, a shape with the wrong number of robots, a schedule naming
     an unknown shape, ... (each message names the key path, the value and the rule, and points to
     docs/spec_format.md)
  3  infeasible design, with the reason: e.g. beta <= 0 (the observers' invariant zero -a/beta is then
     unstable), an unstable decentralized fixed mode, an uncontrollable plant, expected_poles not matching
     eig(A + B F), no exact observer and the approximate one unstable, given observers giving an unstable loop
  4  I/O error: the spec or a file it references cannot be read, or the output cannot be written
  5  internal error (a bug: please report it)
)";
}

namespace
{
bool writeText(const std::string& path, const std::string& text, std::ostream& err)
{
  std::string error;
  if (!writeFileAtomically(path, text, &error))
  {
    err << "design_formation: I/O error: " << error << "\n";
    return false;
  }
  return true;
}

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err)
{
  std::string spec_path, output_path, report_path, observers_path;
  bool have_output = false, have_report = false, check_mode = false;
  const auto usage_error = [&err](const std::string& message) {
    err << "design_formation: " << message << "\n(see design_formation --help)\n";
    return EXIT_USAGE;
  };
  for (size_t a = 0; a < args.size(); ++a)
  {
    const std::string& arg = args[a];
    const bool has_value = a + 1 < args.size();
    if (arg == "-h" || arg == "--help")
    {
      out << designFormationUsage();
      return EXIT_OK;
    }
    if (arg == "-o" || arg == "--output")
    {
      if (!has_value || have_output)
      {
        return usage_error(have_output ? "-o given twice" : "-o needs a file name (or - for stdout)");
      }
      output_path = args[++a];
      have_output = true;
    }
    else if (arg == "--report")
    {
      if (!has_value || have_report)
      {
        return usage_error(have_report ? "--report given twice" : "--report needs a file name");
      }
      report_path = args[++a];
      have_report = true;
    }
    else if (arg == "--check-observers")
    {
      if (!has_value || check_mode)
      {
        return usage_error(check_mode ? "--check-observers given twice" : "--check-observers needs a file name");
      }
      observers_path = args[++a];
      check_mode = true;
    }
    else if (arg.size() > 1 && arg[0] == '-')
    {
      return usage_error("unknown option " + arg);
    }
    else if (spec_path.empty())
    {
      spec_path = arg;
    }
    else
    {
      std::string message = "more than one spec given (";
      message.append(spec_path).append(", ").append(arg).append(")");
      return usage_error(message);
    }
  }
  if (spec_path.empty())
  {
    return usage_error("no spec given");
  }
  if (!have_output && !check_mode)
  {
    return usage_error("no output given: use -o DESIGN.yaml, or -o - for stdout");
  }
  if (have_report && report_path == "-")
  {
    return usage_error("--report needs a file name (the report goes to stderr by default)");
  }

  SpecParseResult parsed = parseSpecFile(spec_path);
  if (parsed.ok() && check_mode)
  {
    // The check replaces whatever observer method the spec names.
    ObserverSpec& observer = parsed.spec.observer;
    observer.method = ObserverMethod::GIVEN;
    observer.given_source = observers_path;
    observer.given.clear();
    bool io_error = false;
    if (!parseGivenObserversFile(observers_path, parsed.spec, observers_path, &observer.given, &parsed.errors,
                                 &io_error))
    {
      parsed.status = io_error ? SpecStatus::IO_ERROR : SpecStatus::INVALID;
    }
  }
  if (!parsed.ok())
  {
    const bool io = parsed.status == SpecStatus::IO_ERROR;
    err << "design_formation: " << (io ? "I/O error" : "invalid spec") << " (" << spec_path << "):\n";
    for (const auto& e : parsed.errors)
    {
      err << "  " << e << "\n";
    }
    return io ? EXIT_IO_ERROR : EXIT_INVALID_SPEC;
  }

  const DesignOutcome outcome = designFormation(parsed.spec);
  const std::string report = fullReport(outcome);
  const bool success = outcome.status == DesignStatus::SUCCESS;
  const bool consistent = success && (!check_mode || outcome.given_check.stated_exact);

  if (check_mode)
  {
    if (have_report ? !writeText(report_path, report, err) : !(out << report))
    {
      return EXIT_IO_ERROR;
    }
  }
  if (!success)
  {
    err << "design_formation: " << (outcome.status == DesignStatus::INFEASIBLE ? "infeasible design" : "invalid spec")
        << " (" << spec_path << "): " << outcome.reason << "\n";
    if (!check_mode)
    {
      err << "\n" << report;
    }
    return outcome.status == DesignStatus::INFEASIBLE ? EXIT_INFEASIBLE : EXIT_INVALID_SPEC;
  }
  if (have_output)
  {
    const std::string yaml = writeDesign(outcome.design);
    if (output_path == "-")
    {
      out << yaml;
      out.flush();
      if (!out)
      {
        err << "design_formation: I/O error: cannot write the design to stdout\n";
        return EXIT_IO_ERROR;
      }
    }
    else if (!writeText(output_path, yaml, err))
    {
      return EXIT_IO_ERROR;
    }
  }
  if (!check_mode)
  {
    if (have_report)
    {
      if (!writeText(report_path, report, err))
      {
        return EXIT_IO_ERROR;
      }
    }
    else
    {
      err << report;
    }
  }
  if (check_mode && !consistent)
  {
    err << "design_formation: the given observers violate (20)-(22) in the stated ordering (see the report)\n";
    return EXIT_INFEASIBLE;
  }
  return EXIT_OK;
}

}  // namespace

int runDesignFormation(const std::vector<std::string>& args, std::ostream& out, std::ostream& err)
{
  try
  {
    return run(args, out, err);
  }
  catch (const std::exception& e)
  {
    err << "design_formation: internal error: " << e.what() << "\n";
    return EXIT_INTERNAL_ERROR;
  }
}

}  // namespace observer_design
