// reduceSpec: the rules of README.md "Reduction rules" on the repository's scenarios and on small specs.
#include <formation_supervisor/spec_reduction.h>

#include "scenario_sets.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace formation_supervisor
{
namespace
{
using observer_design::FormationSpec;
using observer_design::parseSpecFile;
using observer_design::parseSpecText;

const std::vector<std::string>& SCENARIOS = testScenarios();

/// True if `edges` over m vertices is a spanning tree (m - 1 edges, no cycle).
bool isSpanningTree(const std::vector<std::array<int, 2>>& edges, int m)
{
  if (static_cast<int>(edges.size()) != m - 1)
  {
    return false;
  }
  std::vector<int> parent(static_cast<size_t>(m));
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int v) {
    while (parent[v] != v)
    {
      v = parent[v] = parent[parent[v]];
    }
    return v;
  };
  for (const auto& e : edges)
  {
    if (e[0] < 0 || e[1] < 0 || e[0] >= m || e[1] >= m || e[0] == e[1])
    {
      return false;
    }
    const int a = find(e[0]);
    const int b = find(e[1]);
    if (a == b)
    {
      return false;
    }
    parent[a] = b;
  }
  return true;
}

TEST(SpecReduction, KeepSlotsKeepsEveryRemainingRobotsSlotPoseAndWeights)
{
  const FormationSpec spec = loadScenario("turn5");
  const SpecReduction r = reduceSpec(spec, {"robot1", "robot2", "robot4", "robot5"});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.spec.robots, (std::vector<std::string>{"robot1", "robot2", "robot4", "robot5"}));
  EXPECT_EQ(r.kept, (std::vector<int>{0, 1, 3, 4}));
  ASSERT_EQ(r.spec.shapes.size(), 1U);
  for (int j = 0; j < 4; ++j)
  {
    EXPECT_EQ(r.spec.shapes[0].offsets.row(j), spec.shapes[0].offsets.row(r.kept[j]));
    EXPECT_EQ(r.spec.scenario.initial_poses[j].x, spec.scenario.initial_poses[r.kept[j]].x);
    EXPECT_EQ(r.spec.controller.r[j], spec.controller.r[r.kept[j]]);
  }
  EXPECT_EQ(r.spec.platoon_functions.tree, "chain");
  EXPECT_EQ(r.spec.platoon_functions.edges, (std::vector<std::array<int, 2>>{{0, 1}, {1, 2}, {2, 3}}));
  EXPECT_EQ(r.spec.numFunctions(), 7);
  EXPECT_EQ(r.spec.controller.q_diagonal.size(), 11);
  EXPECT_EQ(r.spec.scenario.schedule.size(), spec.scenario.schedule.size());
  // The scenario text carries the kept robots' poses, the rest verbatim.
  const YAML::Node scenario = YAML::Load(r.spec.scenario_yaml);
  ASSERT_EQ(scenario["initial_poses"].size(), 4U);
  EXPECT_EQ(scenario["initial_poses"][2][1].as<double>(), -1.0);
  EXPECT_EQ(scenario["schedule"].size(), 2U);
  EXPECT_EQ(scenario["settle_time"].as<double>(), 40.0);
}

TEST(SpecReduction, ActiveOrderDoesNotMatterAndTheFullSetIsTheSpec)
{
  const FormationSpec spec = loadScenario("switch3");
  const SpecReduction shuffled = reduceSpec(spec, {"robot3", "robot1"});
  ASSERT_TRUE(shuffled.ok());
  EXPECT_EQ(shuffled.spec.robots, (std::vector<std::string>{"robot1", "robot3"}));
  const SpecReduction all = reduceSpec(spec, {"robot2", "robot3", "robot1"});
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all.spec.robots, spec.robots);
  EXPECT_EQ(all.spec.platoon_functions.edges, spec.platoon_functions.edges);
  for (size_t s = 0; s < spec.shapes.size(); ++s)
  {
    EXPECT_EQ(all.spec.shapes[s].offsets, spec.shapes[s].offsets);
  }
}

TEST(SpecReduction, StarWhoseHubIsLostGetsTheFirstRemainingRobotAsHub)
{
  const FormationSpec spec = loadScenario("wedge3");
  ASSERT_EQ(spec.platoon_functions.tree, "star");
  const SpecReduction r = reduceSpec(spec, {"robot2", "robot3"});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.spec.platoon_functions.tree, "star");
  EXPECT_EQ(r.spec.platoon_functions.edges, (std::vector<std::array<int, 2>>{{0, 1}}));
  const auto parsed = parseSpecText(
      "name: s5\nrobots: [a, b, c, d, e]\nnominal_speed: 0.25\nplatoon_functions: {tree: star, beta: 0.12}\n"
      "shapes: {line: [[0, 0], [0, 1], [0, 2], [0, 3], [0, 4]]}\ncontroller: {method: lqr}\n");
  ASSERT_TRUE(parsed.ok()) << parsed.errorText();
  const SpecReduction hubless = reduceSpec(parsed.spec, {"b", "d", "e"});
  ASSERT_TRUE(hubless.ok());
  EXPECT_EQ(hubless.spec.platoon_functions.edges, (std::vector<std::array<int, 2>>{{0, 1}, {0, 2}}));
  // The edge rule gives the same trees as the generators for chains and stars.
  EXPECT_EQ(reduceTreeEdges(parsed.spec.platoon_functions.edges, 5, {1, 3, 4}),
            (std::vector<std::array<int, 2>>{{0, 1}, {0, 2}}));
  const std::vector<std::array<int, 2>> chain5 = {{0, 1}, {1, 2}, {2, 3}, {3, 4}};
  EXPECT_EQ(reduceTreeEdges(chain5, 5, {0, 1, 3, 4}), (std::vector<std::array<int, 2>>{{0, 1}, {2, 3}, {1, 2}}));
}

TEST(SpecReduction, ExplicitEdgeListReconnectsTheLostRobotsNeighboursThroughTheFirst)
{
  const auto parsed = parseSpecText(
      "name: t4\nrobots: [a, b, c, d]\nnominal_speed: 0.25\n"
      "platoon_functions: {tree: [[a, b], [b, c], [b, d]], beta: 0.12}\n"
      "shapes: {line: [[0, 0], [0, 1], [0, 2], [0, 3]]}\ncontroller: {method: lqr, q: [1, 2, 3, 4, 5, 6, 7, 8, 9, "
      "10, 11]}\n");
  ASSERT_TRUE(parsed.ok()) << parsed.errorText();
  const SpecReduction r = reduceSpec(parsed.spec, {"a", "c", "d"});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.spec.platoon_functions.tree, "edges");
  // b's neighbours a, c, d are joined through a (the lowest index): a-c, a-d.
  EXPECT_EQ(r.spec.platoon_functions.edges, (std::vector<std::array<int, 2>>{{0, 1}, {0, 2}}));
  // Weights: theta_bar of a, c, d; new edges get the mean of their block; the lateral weight is kept.
  const auto& q = r.spec.controller.q_diagonal;
  ASSERT_EQ(q.size(), 8);
  EXPECT_EQ(q(0), 1.0);
  EXPECT_EQ(q(1), 3.0);
  EXPECT_EQ(q(2), 4.0);
  EXPECT_DOUBLE_EQ(q(3), 6.0);  // mean of 5, 6, 7
  EXPECT_DOUBLE_EQ(q(5), 9.0);  // mean of 8, 9, 10
  EXPECT_EQ(q(7), 11.0);
  const SpecReduction leaf = reduceSpec(parsed.spec, {"a", "b", "c"});
  ASSERT_TRUE(leaf.ok());
  EXPECT_EQ(leaf.spec.platoon_functions.edges, (std::vector<std::array<int, 2>>{{0, 1}, {1, 2}}));
  EXPECT_EQ(leaf.spec.controller.q_diagonal(3), 5.0);  // edge a-b kept with its own weight
}

TEST(SpecReduction, TreeReductionAlwaysSpansTheRemainingRobots)
{
  std::mt19937 random(12);
  for (int trial = 0; trial < 500; ++trial)
  {
    const int n = 2 + static_cast<int>(random() % 12);
    std::vector<std::array<int, 2>> edges;
    for (int v = 1; v < n; ++v)
    {
      edges.push_back({static_cast<int>(random() % v), v});  // a random tree
    }
    std::vector<int> kept;
    for (int v = 0; v < n; ++v)
    {
      if (random() % 3 != 0)
      {
        kept.push_back(v);
      }
    }
    if (kept.empty())
    {
      kept.push_back(n - 1);
    }
    const auto reduced = reduceTreeEdges(edges, n, kept);
    EXPECT_TRUE(isSpanningTree(reduced, static_cast<int>(kept.size()))) << "trial " << trial;
  }
}

TEST(SpecReduction, RefusesNoRobotUnknownOrRepeatedRobotsAndFullTeamOnlyMethods)
{
  const FormationSpec spec = loadScenario("wedge3");
  EXPECT_NE(reduceSpec(spec, {}).error.find("no robot left"), std::string::npos);
  EXPECT_NE(reduceSpec(spec, {"robot1", "robot9"}).error.find("unknown robot 'robot9'"), std::string::npos);
  EXPECT_NE(reduceSpec(spec, {"robot1", "robot1"}).error.find("named twice"), std::string::npos);
  const auto paper = parseSpecFile(std::string(SCENARIO_DIR) + "/paper_section4.yaml");
  ASSERT_TRUE(paper.ok()) << paper.errorText();
  EXPECT_NE(reduceSpec(paper.spec, {"robot1"}).error.find("explicit platoon_functions.H"), std::string::npos);
  const auto poles = parseSpecText(
      "name: p\nrobots: [a, b]\nnominal_speed: 0.25\nplatoon_functions: {tree: chain, beta: 0.12}\n"
      "shapes: {line: [[0, 0], [0, 1]]}\ncontroller: {method: poles, poles: [-1, -2, -3, -4, -5]}\n");
  ASSERT_TRUE(poles.ok()) << poles.errorText();
  EXPECT_NE(reduceSpec(poles.spec, {"a"}).error.find("only lqr"), std::string::npos);
}

TEST(SpecReduction, SingleRobotKeepsOneLateralFunction)
{
  const FormationSpec spec = loadScenario("switch3");
  const SpecReduction r = reduceSpec(spec, {"robot2"});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(r.spec.platoon_functions.edges.empty());
  EXPECT_EQ(r.spec.numFunctions(), 1);
  EXPECT_EQ(r.spec.stateDimension(), 2);
  EXPECT_EQ(r.spec.scenario.initial_poses.size(), 1U);
}

TEST(CloseRanks, LineClosesTheGapFromTheSmallerSideAndEndsDoNotMove)
{
  const FormationSpec spec = loadScenario("turn5");  // line q = 2, 1, 0, -1, -2
  const observer_design::Matrix& line = spec.shapes[0].offsets;
  EXPECT_EQ(shapeAxis(line), ShapeAxis::ACROSS);
  // Middle robot lost: both sides would move one robot by 1 m; the tie goes to the left (first) run.
  EXPECT_EQ(closeRanksAssignment(line, {0, 1, 3, 4}), (std::vector<int>{0, 1, 2, 3}));
  // robot2 lost: robot1 steps right into robot2's slot (1 m) rather than robots 3-5 stepping left (3 m).
  EXPECT_EQ(closeRanksAssignment(line, {0, 2, 3, 4}), (std::vector<int>{1, 2, 3, 4}));
  // An end robot lost: nobody moves.
  EXPECT_EQ(closeRanksAssignment(line, {1, 2, 3, 4}), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(closeRanksAssignment(line, {0, 1, 2, 3}), (std::vector<int>{0, 1, 2, 3}));
  const SpecReduction r = reduceSpec(spec, {"robot1", "robot2", "robot4", "robot5"}, ReductionRule::CLOSE_RANKS);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.spec.shapes[0].offsets.col(1).transpose(), Eigen::RowVector4d(2.0, 1.0, 0.0, -1.0));
}

TEST(CloseRanks, ColumnAndLineOfSwitch3)
{
  const FormationSpec spec = loadScenario("switch3");
  // column p = 0.8, 0, -0.8: losing the leader leaves the others where they are; losing the middle one lets the
  // last robot move up.
  const observer_design::Matrix& column = spec.shapes[0].offsets;
  EXPECT_EQ(shapeAxis(column), ShapeAxis::ALONG);
  EXPECT_EQ(closeRanksAssignment(column, {1, 2}), (std::vector<int>{1, 2}));
  EXPECT_EQ(closeRanksAssignment(column, {0, 2}), (std::vector<int>{0, 1}));
  // line q = 0, 0.9, -0.9 (robot1 in the centre): robot1 lost, robot2 stays on the left and robot3 moves into the
  // centre; never robot3 to the left of robot2.
  const observer_design::Matrix& line = spec.shapes[2].offsets;
  EXPECT_EQ(closeRanksAssignment(line, {1, 2}), (std::vector<int>{1, 0}));
}

TEST(CloseRanks, KeepsTheRobotsOrderAlongEveryShapesAxisForOneAndTwoLosses)
{
  int checked = 0;
  for (const auto& name : SCENARIOS)
  {
    const FormationSpec spec = loadScenario(name);
    for (const auto& remaining : oneAndTwoLosses(spec.robots))
    {
      const SpecReduction r = reduceSpec(spec, remaining, ReductionRule::CLOSE_RANKS);
      ASSERT_TRUE(r.ok()) << r.error;
      for (size_t s = 0; s < spec.shapes.size(); ++s)
      {
        const auto& full = spec.shapes[s].offsets;
        const std::vector<int> sorted = slotsAlongAxis(full, shapeAxis(full));
        std::vector<int> rank(sorted.size());
        for (size_t k = 0; k < sorted.size(); ++k)
        {
          rank[sorted[k]] = static_cast<int>(k);
        }
        const std::vector<int>& slots = r.slots[s];
        std::vector<int> used(slots);
        std::sort(used.begin(), used.end());
        EXPECT_EQ(std::adjacent_find(used.begin(), used.end()), used.end()) << "a slot given twice";
        for (size_t a = 0; a < slots.size(); ++a)
        {
          EXPECT_EQ(r.spec.shapes[s].offsets.row(static_cast<Eigen::Index>(a)), full.row(slots[a]));
          for (size_t b = 0; b < slots.size(); ++b)
          {
            // Order along the axis before (own slots) and after (new slots) is the same.
            if (rank[r.kept[a]] < rank[r.kept[b]])
            {
              EXPECT_LT(rank[slots[a]], rank[slots[b]]) << name << " shape " << spec.shapes[s].name;
              ++checked;
            }
          }
        }
        // The new slots are a contiguous run of the sorted slots.
        std::vector<int> ranks;
        for (const int slot : slots)
        {
          ranks.push_back(rank[slot]);
        }
        std::sort(ranks.begin(), ranks.end());
        EXPECT_EQ(ranks.back() - ranks.front() + 1, static_cast<int>(ranks.size()));
      }
    }
  }
  EXPECT_GT(checked, 50);
}

TEST(ReductionRule, NamesRoundTrip)
{
  ReductionRule rule = ReductionRule::KEEP_SLOTS;
  EXPECT_TRUE(parseReductionRule("close_ranks", &rule));
  EXPECT_EQ(rule, ReductionRule::CLOSE_RANKS);
  EXPECT_STREQ(toString(rule), "close_ranks");
  EXPECT_TRUE(parseReductionRule("keep_slots", &rule));
  EXPECT_EQ(rule, ReductionRule::KEEP_SLOTS);
  EXPECT_FALSE(parseReductionRule("keep", &rule));
}

}  // namespace
}  // namespace formation_supervisor
