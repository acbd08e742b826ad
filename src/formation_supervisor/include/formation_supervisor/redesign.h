// Online redesign for the robots that remain: reduce the spec (spec_reduction.h), design and verify it with
// observer_design's pipeline (designFormation: the same stages and acceptance checks as design_formation),
// serialise it with formation_design's one writer, and number it.
//
//   Redesigner redesigner(spec);                       // spec as parseSpecFile read it
//   RedesignResult r = redesigner.redesign({"robot1", "robot2", "robot4"});
//   if (r.ok()) publishLatched(r.version, r.robots, r.design_yaml);   // the ROS shell's job
//   else        report(r.error);                         // nothing changes; the previous design stays active
//
// Plain C++17, no ROS; the central machine only (it links SLICOT and Ceres through observer_design).
#ifndef FORMATION_SUPERVISOR_REDESIGN_H
#define FORMATION_SUPERVISOR_REDESIGN_H

#include <formation_supervisor/spec_reduction.h>

#include <observer_design/pipeline.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace formation_supervisor
{
/// The key of the design file's `scenario` block that carries the supervisor's numbering (README.md):
///   scenario: {..., supervisor: {design_version: 3, active_robots: [robot1, robot2], team: [...], rule: ...}}
constexpr const char* SUPERVISOR_SCENARIO_KEY = "supervisor";

struct RedesignOptions
{
  ReductionRule rule = ReductionRule::KEEP_SLOTS;
  /// Parse the written text back with formation_design's reader (parseDesign) before accepting it. Costs about as
  /// much as the design itself at N = 50 (a whole read); the tests turn it on.
  bool read_back = false;
  int first_version = 1;  ///< the version of the first successful redesign
  observer_design::DesignOptions design;
};

/// Seconds per step of one redesign (wall clock, steady_clock).
struct RedesignTimings
{
  double reduce = 0.0;     ///< reduceSpec
  double design = 0.0;     ///< designFormation (its stages in `stages`, verification included)
  double verify = 0.0;     ///< the acceptance re-check of the outcome (status, stable closed loop, every mode)
  double serialise = 0.0;  ///< writeDesign (and the scenario's supervisor block)
  double read_back = 0.0;  ///< parseDesign of the text (0 unless RedesignOptions::read_back)
  double lookup = 0.0;     ///< a precomputed design taken from the cache (reduce, design, verify are then 0)
  double total = 0.0;
  std::vector<observer_design::StageTiming> stages;  ///< designFormation's own stages (model .. track_modes)
};

struct RedesignResult
{
  std::string error;                ///< empty on success: why the design was refused (the pipeline's reason)
  int version = 0;                  ///< > 0 on success, increasing by 1 per successful redesign; 0 on failure
  std::vector<std::string> robots;  ///< the robots of the design, in the team's order
  ReductionRule rule = ReductionRule::KEEP_SLOTS;
  std::string design_yaml;              ///< the design file text (docs/design_file.md); empty on failure
  observer_design::Design design;       ///< the design as written (complete only on success)
  observer_design::FormationSpec spec;  ///< the reduced spec it was designed from
  std::vector<std::string> notes;       ///< adaptations made by the reduction
  RedesignTimings timings;
  bool from_cache = false;  ///< the design was precomputed (Redesigner::precompute or store)

  bool ok() const { return error.empty(); }
};

/// Redesigns one spec for changing sets of robots, numbering the successful designs. Not thread-safe; the
/// supervisor keeps at most one redesign in flight (supervisor.h).
class Redesigner
{
public:
  explicit Redesigner(observer_design::FormationSpec spec, RedesignOptions options = RedesignOptions());

  /// The design for `active` (any order; the design keeps the team's order) by the options' rule.
  RedesignResult redesign(const std::vector<std::string>& active);
  /// The same with an explicit rule.
  RedesignResult redesign(const std::vector<std::string>& active, ReductionRule rule);

  /// Designs `active` now and keeps it, so that a later redesign for the same robots and rule only numbers and
  /// serialises it (e.g. every single loss, prepared at start). False (with the reason in the result) when the
  /// set has no design. Consumes no version.
  RedesignResult precompute(const std::vector<std::string>& active, ReductionRule rule);
  /// Keeps a successful result of redesignFor (computed elsewhere, e.g. in a worker thread, with this spec and
  /// options) for later redesigns. False for a failed result.
  bool store(const RedesignResult& result);
  /// Precomputes every set with one robot lost, by the options' rule; returns how many have a design.
  int precomputeSingleLosses();
  size_t cacheSize() const { return cache_.size(); }
  void clearCache() { cache_.clear(); }

  /// The version of the last successful redesign (first_version - 1 before any).
  int lastVersion() const { return next_version_ - 1; }
  const observer_design::FormationSpec& spec() const { return spec_; }
  const RedesignOptions& options() const { return options_; }

private:
  observer_design::FormationSpec spec_;
  RedesignOptions options_;
  int next_version_;
  /// Precomputed designs by (robots in team order, rule).
  std::map<std::pair<std::vector<std::string>, ReductionRule>, RedesignResult> cache_;
};

/// One redesign with a given version number (what Redesigner::redesign does without the counter and the cache).
/// A pure function of its arguments: safe to run in another thread.
RedesignResult redesignFor(const observer_design::FormationSpec& spec, const std::vector<std::string>& active,
                           int version, const RedesignOptions& options = RedesignOptions());

/// The supervisor block of a design's scenario (version 0 and empty lists when absent). Throws YAML::Exception
/// only for a scenario text that does not parse.
struct SupervisorStamp
{
  int design_version = 0;
  std::vector<std::string> active_robots;
  std::vector<std::string> team;
  std::string rule;
};
SupervisorStamp readSupervisorStamp(const std::string& scenario_yaml);

}  // namespace formation_supervisor

#endif  // FORMATION_SUPERVISOR_REDESIGN_H
