// The spec for the robots that remain: a formation spec (observer_design's FormationSpec, as its one spec
// reader parsed it) reduced to a subset of its robots, by a documented rule (README.md, "Reduction rules").
//
//   SpecReduction r = reduceSpec(spec, {"robot1", "robot2", "robot4", "robot5"}, ReductionRule::KEEP_SLOTS);
//   if (!r.ok()) std::cerr << r.error;           // fewer than 1 robot, an unknown or repeated robot, ...
//   DesignOutcome outcome = designFormation(r.spec);
//
// Plain C++17 (Eigen, yaml-cpp); no ROS. Never throws for bad input: the error says what is wrong.
#ifndef FORMATION_SUPERVISOR_SPEC_REDUCTION_H
#define FORMATION_SUPERVISOR_SPEC_REDUCTION_H

#include <observer_design/spec.h>

#include <array>

#include <string>
#include <vector>

namespace formation_supervisor
{
/// How a shape's slots are given to the robots that remain.
enum class ReductionRule
{
  /// Every remaining robot keeps its slot in every shape; the lost robots' slots stay empty. No remaining robot
  /// moves because of the loss, so none crosses another (the default).
  KEEP_SLOTS,
  /// Per shape, the remaining robots close the gaps along the shape's axis: in their order along the axis they
  /// take a contiguous run of the full shape's slots (sorted along the axis), the run that moves them least.
  CLOSE_RANKS
};

const char* toString(ReductionRule rule);
/// "keep_slots" | "close_ranks"; false for anything else.
bool parseReductionRule(const std::string& text, ReductionRule* rule);

/// The axis of a shape for close_ranks: p (along the path, sorted front first) or q (across, sorted left first).
enum class ShapeAxis
{
  ALONG,
  ACROSS
};

/// close_ranks' axis of a shape (N x 2 offsets): the coordinate with the larger spread (max - min); a tie (a
/// single slot, a symmetric shape) is ACROSS.
ShapeAxis shapeAxis(const observer_design::Matrix& offsets);

/// The full shape's slot indices sorted along `axis`: by p descending (ALONG) or q descending (ACROSS), ties by
/// the other coordinate descending, then by robot index.
std::vector<int> slotsAlongAxis(const observer_design::Matrix& offsets, ShapeAxis axis);

/// close_ranks for one shape: for each kept robot (indices into the full team, in team order), the slot
/// (index into the full shape) it takes. See README.md, "close_ranks".
std::vector<int> closeRanksAssignment(const observer_design::Matrix& offsets, const std::vector<int>& kept);

/// The spanning tree over the kept robots (team indices, in team order) from the full tree's edges: each lost
/// robot is removed in turn and its remaining neighbours are joined through the first of them (lowest team
/// index); the edges are then renumbered 0.. in kept order. On a chain this joins the two neighbours (a chain
/// again), on a star whose hub is lost the first remaining robot becomes the hub.
std::vector<std::array<int, 2>> reduceTreeEdges(const std::vector<std::array<int, 2>>& edges, int team_size,
                                                const std::vector<int>& kept);

struct SpecReduction
{
  std::string error;                    ///< empty on success
  observer_design::FormationSpec spec;  ///< the reduced spec (valid only on success)
  std::vector<int> kept;                ///< team index of each robot of the reduced spec
  /// Per shape of the spec (in order), per robot of the reduced spec: the slot of the full shape it takes.
  std::vector<std::vector<int>> slots;
  std::vector<std::string> notes;  ///< what was adapted (e.g. "controller.expected_poles dropped")

  bool ok() const { return error.empty(); }
};

/// The spec for `active` robots (a non-empty subset of spec.robots; their order in `active` does not matter, the
/// reduced spec keeps the team's order). With all robots, the spec itself. Refused (error set): no robot, an
/// unknown or repeated robot name, explicit platoon functions (H), controller methods `poles` and `given`,
/// observer method `given` (they are sized for the full team).
SpecReduction reduceSpec(const observer_design::FormationSpec& spec, const std::vector<std::string>& active,
                         ReductionRule rule = ReductionRule::KEEP_SLOTS);

}  // namespace formation_supervisor

#endif  // FORMATION_SUPERVISOR_SPEC_REDUCTION_H
