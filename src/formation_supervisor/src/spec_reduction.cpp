// Reduction of a formation spec to the robots that remain (README.md, "Reduction rules").
#include <formation_supervisor/spec_reduction.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <set>

namespace formation_supervisor
{
namespace
{
using observer_design::ControllerMethod;
using observer_design::FormationSpec;
using observer_design::Matrix;
using observer_design::ObserverMethod;
using observer_design::Shape;
using observer_design::Vector;

/// Relative tolerance under which two close_ranks windows count as equally good (the first one wins).
constexpr double COST_TIE_TOLERANCE = 1e-12;

std::string joinNames(const std::vector<std::string>& names)
{
  std::string text;
  for (const auto& name : names)
  {
    text += (text.empty() ? "" : ", ") + name;
  }
  return text;
}

/// The scenario block with only the kept robots' initial poses (everything else verbatim).
std::string reducedScenarioYaml(const std::string& scenario_yaml, const std::vector<int>& kept)
{
  if (scenario_yaml.empty())
  {
    return scenario_yaml;
  }
  YAML::Node scenario = YAML::Load(scenario_yaml);
  const YAML::Node poses = scenario["initial_poses"];
  if (poses && poses.IsSequence())
  {
    YAML::Node reduced(YAML::NodeType::Sequence);
    for (const int index : kept)
    {
      reduced.push_back(poses[static_cast<size_t>(index)]);
    }
    scenario["initial_poses"] = reduced;
  }
  YAML::Emitter emitter;
  emitter << scenario;
  return emitter.c_str();
}

/// The LQR state weights for the reduced state S = [theta_bar (kept); along edges; across edges; lateral].
Vector reducedStateWeights(const FormationSpec& spec, const std::vector<int>& kept,
                           const std::vector<std::array<int, 2>>& new_edges)
{
  const Vector& q = spec.controller.q_diagonal;
  const int n_team = spec.numRobots();
  const int m = static_cast<int>(kept.size());
  const int n_new = m + 2 * m - 1;
  if (q.size() == 0 || (q.array() == q(0)).all())
  {
    return Vector::Constant(n_new, q.size() == 0 ? 1.0 : q(0));
  }
  const auto& old_edges = spec.platoon_functions.edges;
  const int e_team = n_team - 1;
  Vector reduced(n_new);
  for (int j = 0; j < m; ++j)
  {
    reduced(j) = q(kept[j]);
  }
  const double mean_along = e_team > 0 ? q.segment(n_team, e_team).mean() : 1.0;
  const double mean_across = e_team > 0 ? q.segment(n_team + e_team, e_team).mean() : 1.0;
  for (int e = 0; e + 1 < m; ++e)
  {
    const int a = kept[new_edges[e][0]];
    const int b = kept[new_edges[e][1]];
    double along = mean_along;
    double across = mean_across;
    for (int f = 0; f < e_team; ++f)
    {
      if ((old_edges[f][0] == a && old_edges[f][1] == b) || (old_edges[f][0] == b && old_edges[f][1] == a))
      {
        along = q(n_team + f);
        across = q(n_team + e_team + f);
      }
    }
    reduced(m + e) = along;
    reduced(m + (m - 1) + e) = across;
  }
  reduced(n_new - 1) = q(q.size() - 1);
  return reduced;
}

}  // namespace

const char* toString(ReductionRule rule)
{
  return rule == ReductionRule::CLOSE_RANKS ? "close_ranks" : "keep_slots";
}

bool parseReductionRule(const std::string& text, ReductionRule* rule)
{
  if (text == "keep_slots")
  {
    *rule = ReductionRule::KEEP_SLOTS;
    return true;
  }
  if (text == "close_ranks")
  {
    *rule = ReductionRule::CLOSE_RANKS;
    return true;
  }
  return false;
}

ShapeAxis shapeAxis(const Matrix& offsets)
{
  if (offsets.rows() == 0)
  {
    return ShapeAxis::ACROSS;
  }
  const double spread_p = offsets.col(0).maxCoeff() - offsets.col(0).minCoeff();
  const double spread_q = offsets.col(1).maxCoeff() - offsets.col(1).minCoeff();
  return spread_p > spread_q ? ShapeAxis::ALONG : ShapeAxis::ACROSS;
}

std::vector<int> slotsAlongAxis(const Matrix& offsets, ShapeAxis axis)
{
  const int main = axis == ShapeAxis::ALONG ? 0 : 1;
  const int other = 1 - main;
  std::vector<int> order(static_cast<size_t>(offsets.rows()));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (offsets(a, main) != offsets(b, main))
    {
      return offsets(a, main) > offsets(b, main);
    }
    return offsets(a, other) > offsets(b, other);
  });
  return order;
}

std::vector<int> closeRanksAssignment(const Matrix& offsets, const std::vector<int>& kept)
{
  const std::vector<int> sorted = slotsAlongAxis(offsets, shapeAxis(offsets));
  const int n = static_cast<int>(sorted.size());
  const int m = static_cast<int>(kept.size());
  // The kept robots in their order along the axis (their own slots' places in the sorted list).
  std::vector<int> rank_of_slot(static_cast<size_t>(n));
  for (int r = 0; r < n; ++r)
  {
    rank_of_slot[sorted[r]] = r;
  }
  std::vector<int> by_axis(kept);
  std::sort(by_axis.begin(), by_axis.end(), [&](int a, int b) { return rank_of_slot[a] < rank_of_slot[b]; });
  int best_start = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int start = 0; start + m <= n; ++start)
  {
    double cost = 0.0;
    for (int j = 0; j < m; ++j)
    {
      cost += (offsets.row(sorted[start + j]) - offsets.row(by_axis[j])).squaredNorm();
    }
    if (start == 0 || cost < best_cost - COST_TIE_TOLERANCE * (1.0 + best_cost))
    {
      best_cost = cost;
      best_start = start;
    }
  }
  std::vector<int> slot_of_kept(static_cast<size_t>(m));
  for (int j = 0; j < m; ++j)
  {
    const int robot = by_axis[j];
    const auto position = std::find(kept.begin(), kept.end(), robot) - kept.begin();
    slot_of_kept[static_cast<size_t>(position)] = sorted[best_start + j];
  }
  return slot_of_kept;
}

std::vector<std::array<int, 2>> reduceTreeEdges(const std::vector<std::array<int, 2>>& edges, int team_size,
                                                const std::vector<int>& kept)
{
  std::vector<std::set<int>> adjacent(static_cast<size_t>(team_size));
  for (const auto& e : edges)
  {
    adjacent[e[0]].insert(e[1]);
    adjacent[e[1]].insert(e[0]);
  }
  std::vector<bool> is_kept(static_cast<size_t>(team_size), false);
  for (const int k : kept)
  {
    is_kept[k] = true;
  }
  for (int lost = 0; lost < team_size; ++lost)
  {
    if (is_kept[lost])
    {
      continue;
    }
    const std::vector<int> neighbours(adjacent[lost].begin(), adjacent[lost].end());  // sorted by team index
    for (const int v : neighbours)
    {
      adjacent[v].erase(lost);
    }
    adjacent[lost].clear();
    for (size_t t = 1; t < neighbours.size(); ++t)
    {
      adjacent[neighbours[0]].insert(neighbours[t]);
      adjacent[neighbours[t]].insert(neighbours[0]);
    }
  }
  std::vector<int> new_index(static_cast<size_t>(team_size), -1);
  for (size_t j = 0; j < kept.size(); ++j)
  {
    new_index[kept[j]] = static_cast<int>(j);
  }
  // Edges in the order of the full tree where they survive, then the new ones (lower team index first).
  std::vector<std::array<int, 2>> reduced;
  std::set<std::pair<int, int>> done;
  const auto add = [&](int a, int b) {
    const std::pair<int, int> key(std::min(a, b), std::max(a, b));
    if (done.insert(key).second)
    {
      reduced.push_back({new_index[a], new_index[b]});
    }
  };
  for (const auto& e : edges)
  {
    if (is_kept[e[0]] && is_kept[e[1]])
    {
      add(e[0], e[1]);
    }
  }
  for (const int a : kept)
  {
    for (const int b : adjacent[a])
    {
      if (a < b)
      {
        add(a, b);
      }
    }
  }
  return reduced;
}

SpecReduction reduceSpec(const FormationSpec& spec, const std::vector<std::string>& active, ReductionRule rule)
{
  SpecReduction out;
  const std::string where = "formation_supervisor: reducing spec '" + spec.name + "' to [" + joinNames(active) + "]: ";
  if (active.empty())
  {
    out.error = where + "no robot left (at least 1 robot is needed for a design)";
    return out;
  }
  std::vector<bool> chosen(spec.robots.size(), false);
  for (const auto& name : active)
  {
    const auto it = std::find(spec.robots.begin(), spec.robots.end(), name);
    if (it == spec.robots.end())
    {
      out.error = where;
      out.error += "unknown robot '";
      out.error += name;
      out.error += "' (the spec's robots: " + joinNames(spec.robots) + ")";
      return out;
    }
    const auto index = static_cast<size_t>(it - spec.robots.begin());
    if (chosen[index])
    {
      out.error = where;
      out.error += "robot '";
      out.error += name;
      out.error += "' is named twice";
      return out;
    }
    chosen[index] = true;
  }
  if (!spec.platoon_functions.generated)
  {
    out.error = where +
                "explicit platoon_functions.H cannot be reduced (its rows mix the robots' columns); "
                "use generated functions (tree, alpha, beta)";
    return out;
  }
  if (spec.controller.method != ControllerMethod::LQR)
  {
    out.error = where + "controller.method " + observer_design::toString(spec.controller.method) +
                " is sized for the full team (" + std::to_string(spec.stateDimension()) +
                " states); only lqr can be reduced";
    return out;
  }
  if (spec.observer.method == ObserverMethod::GIVEN)
  {
    out.error = where + "observer.method given is sized for the full team; only designed observers can be reduced";
    return out;
  }
  for (size_t i = 0; i < spec.robots.size(); ++i)
  {
    if (chosen[i])
    {
      out.kept.push_back(static_cast<int>(i));
    }
  }
  const int m = static_cast<int>(out.kept.size());
  FormationSpec& r = out.spec;
  r = spec;
  r.robots.clear();
  for (const int k : out.kept)
  {
    r.robots.push_back(spec.robots[k]);
  }
  // Platoon functions: the tree rebuilt over the kept robots; chain and star keep their generator.
  auto& pf = r.platoon_functions;
  if (spec.platoon_functions.tree == "chain" || spec.platoon_functions.tree == "star")
  {
    pf.edges.clear();
    for (int j = 1; j < m; ++j)
    {
      pf.edges.push_back({spec.platoon_functions.tree == "chain" ? j - 1 : 0, j});
    }
  }
  else
  {
    pf.edges = reduceTreeEdges(spec.platoon_functions.edges, spec.numRobots(), out.kept);
  }
  pf.H = Matrix();
  // Shapes: the kept robots' slots, or close_ranks' assignment.
  for (auto& shape : r.shapes)
  {
    const Shape& full =
        *std::find_if(spec.shapes.begin(), spec.shapes.end(), [&](const Shape& s) { return s.name == shape.name; });
    std::vector<int> slots = out.kept;
    if (rule == ReductionRule::CLOSE_RANKS)
    {
      slots = closeRanksAssignment(full.offsets, out.kept);
    }
    shape.offsets.resize(m, 2);
    for (int j = 0; j < m; ++j)
    {
      shape.offsets.row(j) = full.offsets.row(slots[j]);
    }
    out.slots.push_back(slots);
  }
  // Controller: the kept robots' input weights; the state weights mapped onto the new states.
  auto& c = r.controller;
  c.r.clear();
  for (const int k : out.kept)
  {
    c.r.push_back(spec.controller.r[k]);
  }
  c.q_diagonal = reducedStateWeights(spec, out.kept, pf.edges);
  if (!c.expected_poles.empty())
  {
    c.expected_poles.clear();
    out.notes.push_back("controller.expected_poles dropped (they are the full team's closed-loop poles)");
  }
  // Scenario: the kept robots' initial poses; schedule, track, world and the rest verbatim.
  if (!spec.scenario.initial_poses.empty())
  {
    r.scenario.initial_poses.clear();
    for (const int k : out.kept)
    {
      r.scenario.initial_poses.push_back(spec.scenario.initial_poses[k]);
    }
  }
  try
  {
    r.scenario_yaml = reducedScenarioYaml(spec.scenario_yaml, out.kept);
  }
  catch (const YAML::Exception& e)
  {
    out.error = where + "the spec's scenario block does not parse: " + e.what();
  }
  return out;
}

}  // namespace formation_supervisor
