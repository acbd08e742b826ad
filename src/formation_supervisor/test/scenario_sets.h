// Shared by formation_supervisor's tests: the repository's scenarios and the robot sets that remain after losses.
#ifndef FORMATION_SUPERVISOR_TEST_SCENARIO_SETS_H
#define FORMATION_SUPERVISOR_TEST_SCENARIO_SETS_H

#include <observer_design/spec.h>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace formation_supervisor
{
/// The scenarios every reduction and redesign is tried on (SCENARIO_DIR: the repository's scenarios/).
inline const std::vector<std::string>& testScenarios()
{
  static const std::vector<std::string> names = {"turn5", "switch3", "wedge3", "room_track3"};
  return names;
}

inline observer_design::FormationSpec loadScenario(const std::string& name)
{
  const auto parsed = observer_design::parseSpecFile(std::string(SCENARIO_DIR) + "/" + name + ".yaml");
  EXPECT_TRUE(parsed.ok()) << parsed.errorText();
  return parsed.spec;
}

/// Every subset of the team with one or two robots removed, as the remaining names (team order).
inline std::vector<std::vector<std::string>> oneAndTwoLosses(const std::vector<std::string>& team)
{
  std::vector<std::vector<std::string>> sets;
  const int n = static_cast<int>(team.size());
  for (int a = 0; a < n; ++a)
  {
    for (int b = a; b < n; ++b)
    {
      std::vector<std::string> remaining;
      for (int i = 0; i < n; ++i)
      {
        if (i != a && i != b)
        {
          remaining.push_back(team[i]);
        }
      }
      if (!remaining.empty())
      {
        sets.push_back(remaining);
      }
    }
  }
  return sets;
}

}  // namespace formation_supervisor

#endif  // FORMATION_SUPERVISOR_TEST_SCENARIO_SETS_H
