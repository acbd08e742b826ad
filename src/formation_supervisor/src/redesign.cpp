// Reduce, design, verify, serialise, number (redesign.h).
#include <formation_supervisor/redesign.h>

#include <formation_design/design_file.h>

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <utility>

namespace formation_supervisor
{
namespace
{
using Clock = std::chrono::steady_clock;
using observer_design::DesignOutcome;
using observer_design::DesignStatus;

std::string joinNames(const std::vector<std::string>& names)
{
  std::string text;
  for (const auto& name : names)
  {
    text += (text.empty() ? "" : ", ") + name;
  }
  return text;
}

double secondsBetween(Clock::time_point from, Clock::time_point to)
{
  return std::chrono::duration<double>(to - from).count();
}

/// The acceptance of design_formation, checked again on the outcome: success, a verified and stable closed loop
/// for the straight-path design and every track mode. Empty when accepted, else the reason.
std::string acceptance(const DesignOutcome& outcome)
{
  if (outcome.status != DesignStatus::SUCCESS)
  {
    return (outcome.status == DesignStatus::INVALID_SPEC ? "invalid reduced spec: " : "infeasible: ") + outcome.reason;
  }
  const auto stable = [](const DesignOutcome& o) { return o.verified && o.closed_loop.spectral_abscissa < 0.0; };
  if (!stable(outcome))
  {
    return "the closed loop is not verified stable (spectral abscissa " +
           std::to_string(outcome.closed_loop.spectral_abscissa) + ")";
  }
  for (const auto& mode : outcome.track_modes)
  {
    if (!stable(mode))
    {
      return "track mode (shape '" + mode.mode_shape + "', curvature " + std::to_string(mode.mode_curvature) +
             ") is not verified stable";
    }
  }
  return "";
}

/// The scenario block with the supervisor's stamp (replacing any previous one).
std::string stampedScenario(const std::string& scenario_yaml, int version, const std::vector<std::string>& robots,
                            const std::vector<std::string>& team, ReductionRule rule)
{
  YAML::Node scenario = scenario_yaml.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(scenario_yaml);
  YAML::Node stamp(YAML::NodeType::Map);
  stamp["design_version"] = version;
  stamp["active_robots"] = robots;
  stamp["team"] = team;
  stamp["rule"] = toString(rule);
  stamp["active_robots"].SetStyle(YAML::EmitterStyle::Flow);
  stamp["team"].SetStyle(YAML::EmitterStyle::Flow);
  scenario[SUPERVISOR_SCENARIO_KEY] = stamp;
  YAML::Emitter emitter;
  emitter << scenario;
  return emitter.c_str();
}

}  // namespace

RedesignResult redesignFor(const observer_design::FormationSpec& spec, const std::vector<std::string>& active,
                           int version, const RedesignOptions& options)
{
  RedesignResult result;
  result.rule = options.rule;
  const auto start = Clock::now();
  SpecReduction reduction = reduceSpec(spec, active, options.rule);
  const auto reduced = Clock::now();
  result.timings.reduce = secondsBetween(start, reduced);
  if (!reduction.ok())
  {
    result.error = reduction.error;
    result.timings.total = result.timings.reduce;
    return result;
  }
  result.robots = reduction.spec.robots;
  result.notes = reduction.notes;

  DesignOutcome outcome = observer_design::designFormation(reduction.spec, options.design);
  const auto designed = Clock::now();
  result.timings.design = secondsBetween(reduced, designed);
  result.timings.stages = outcome.timings;

  const std::string refused = acceptance(outcome);
  const auto verified = Clock::now();
  result.timings.verify = secondsBetween(designed, verified);
  if (!refused.empty())
  {
    result.error = "formation_supervisor: no design for [" + joinNames(result.robots) + "]: " + refused;
    result.spec = std::move(reduction.spec);
    result.timings.total = secondsBetween(start, verified);
    return result;
  }

  result.design = std::move(outcome.design);
  try
  {
    result.design.scenario_yaml =
        stampedScenario(result.design.scenario_yaml, version, result.robots, spec.robots, options.rule);
  }
  catch (const YAML::Exception& e)
  {
    result.error = std::string("formation_supervisor: the scenario block does not parse: ") + e.what();
    return result;
  }
  result.design_yaml = formation_design::writeDesign(result.design);
  const auto serialised = Clock::now();
  result.timings.serialise = secondsBetween(verified, serialised);
  auto finished = serialised;
  if (options.read_back)
  {
    try
    {
      (void)formation_design::parseDesign(result.design_yaml);
    }
    catch (const formation_design::DesignFileError& e)
    {
      result.error = std::string("formation_supervisor: the written design does not read back: ") + e.what();
      result.design_yaml.clear();
    }
    finished = Clock::now();
    result.timings.read_back = secondsBetween(serialised, finished);
  }
  result.timings.total = secondsBetween(start, finished);
  result.spec = std::move(reduction.spec);
  if (result.ok())
  {
    result.version = version;
  }
  return result;
}

Redesigner::Redesigner(observer_design::FormationSpec spec, RedesignOptions options)
  : spec_(std::move(spec)), options_(options), next_version_(options_.first_version)
{}

RedesignResult Redesigner::redesign(const std::vector<std::string>& active)
{
  return redesign(active, options_.rule);
}

RedesignResult Redesigner::redesign(const std::vector<std::string>& active, ReductionRule rule)
{
  RedesignOptions options = options_;
  options.rule = rule;
  const auto start = Clock::now();
  const SpecReduction names = reduceSpec(spec_, active, rule);  // the robots in team order (or the error)
  const auto cached = names.ok() ? cache_.find({names.spec.robots, rule}) : cache_.end();
  if (cached != cache_.end())
  {
    RedesignResult result = cached->second;
    result.from_cache = true;
    result.timings = RedesignTimings();
    const auto found = Clock::now();
    result.timings.lookup = secondsBetween(start, found);
    result.design.scenario_yaml =
        stampedScenario(cached->second.spec.scenario_yaml, next_version_, result.robots, spec_.robots, rule);
    result.design_yaml = formation_design::writeDesign(result.design);
    result.version = next_version_++;
    const auto finished = Clock::now();
    result.timings.serialise = secondsBetween(found, finished);
    result.timings.total = secondsBetween(start, finished);
    return result;
  }
  RedesignResult result = redesignFor(spec_, active, next_version_, options);
  if (result.ok())
  {
    ++next_version_;
  }
  return result;
}

RedesignResult Redesigner::precompute(const std::vector<std::string>& active, ReductionRule rule)
{
  RedesignOptions options = options_;
  options.rule = rule;
  RedesignResult result = redesignFor(spec_, active, 0, options);
  store(result);
  return result;
}

bool Redesigner::store(const RedesignResult& result)
{
  if (!result.ok())
  {
    return false;
  }
  RedesignResult kept = result;
  kept.design_yaml.clear();  // written again with its version when used
  cache_[{kept.robots, kept.rule}] = std::move(kept);
  return true;
}

int Redesigner::precomputeSingleLosses()
{
  int designed = 0;
  for (size_t lost = 0; lost < spec_.robots.size() && spec_.robots.size() > 1; ++lost)
  {
    std::vector<std::string> active = spec_.robots;
    active.erase(active.begin() + static_cast<std::ptrdiff_t>(lost));
    designed += precompute(active, options_.rule).ok() ? 1 : 0;
  }
  return designed;
}

SupervisorStamp readSupervisorStamp(const std::string& scenario_yaml)
{
  SupervisorStamp stamp;
  if (scenario_yaml.empty())
  {
    return stamp;
  }
  const YAML::Node node = YAML::Load(scenario_yaml)[SUPERVISOR_SCENARIO_KEY];
  if (!node || !node.IsMap())
  {
    return stamp;
  }
  stamp.design_version = node["design_version"] ? node["design_version"].as<int>() : 0;
  stamp.active_robots =
      node["active_robots"] ? node["active_robots"].as<std::vector<std::string>>() : std::vector<std::string>();
  stamp.team = node["team"] ? node["team"].as<std::vector<std::string>>() : std::vector<std::string>();
  stamp.rule = node["rule"] ? node["rule"].as<std::string>() : "";
  return stamp;
}

}  // namespace formation_supervisor
