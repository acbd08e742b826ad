#include "formation_control/design.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace formation_control
{
namespace
{
// Thrown inside the parser only; parseDesign turns it into the error string.
struct DesignError
{
  std::string message;
};

[[noreturn]] void fail(const std::string& path, const std::string& what)
{
  throw DesignError{"design file: '" + path + "': " + what};
}

YAML::Node required(const YAML::Node& parent, const std::string& key, const std::string& path)
{
  if (!parent.IsMap())
  {
    fail(path, "expected a map");
  }
  YAML::Node node = parent[key];
  if (!node.IsDefined() || node.IsNull())
  {
    fail(path.empty() ? key : path + "." + key, "missing");
  }
  return node;
}

double toFiniteDouble(const YAML::Node& node, const std::string& path)
{
  double value = 0.0;
  try
  {
    value = node.as<double>();
  }
  catch (const YAML::Exception&)
  {
    fail(path, "expected a number");
  }
  if (!std::isfinite(value))
  {
    fail(path, "not finite");
  }
  return value;
}

std::string toString(const YAML::Node& node, const std::string& path)
{
  if (!node.IsScalar())
  {
    fail(path, "expected a string");
  }
  return node.as<std::string>();
}

// Reads a rows x cols matrix written as a list of rows. Zero rows: `[]`; zero columns: `[]` or r empty rows.
Matrix readMatrix(const YAML::Node& node, int rows, int cols, const std::string& path)
{
  if (!node.IsSequence())
  {
    fail(path, "expected a list of rows");
  }
  Matrix m(rows, cols);
  if (rows == 0 || (cols == 0 && node.size() == 0))
  {
    if (node.size() != 0 && rows == 0)
    {
      fail(path, "expected 0 rows, got " + std::to_string(node.size()));
    }
    return m;
  }
  if (static_cast<int>(node.size()) != rows)
  {
    fail(path, "expected " + std::to_string(rows) + " rows, got " + std::to_string(node.size()));
  }
  for (int i = 0; i < rows; ++i)
  {
    const YAML::Node row = node[i];
    const std::string row_path = path + "[" + std::to_string(i) + "]";
    if (!row.IsSequence() || static_cast<int>(row.size()) != cols)
    {
      fail(row_path, "expected a row of " + std::to_string(cols) + " numbers");
    }
    for (int j = 0; j < cols; ++j)
    {
      m(i, j) = toFiniteDouble(row[j], row_path + "[" + std::to_string(j) + "]");
    }
  }
  return m;
}

// A matrix whose row count is known but whose column count is read from the file (H: k x 3N).
Matrix readMatrixRows(const YAML::Node& node, int cols, const std::string& path)
{
  if (!node.IsSequence() || node.size() == 0)
  {
    fail(path, "expected a non-empty list of rows");
  }
  return readMatrix(node, static_cast<int>(node.size()), cols, path);
}

double positive(const YAML::Node& parent, const std::string& key, const std::string& path)
{
  const double value = toFiniteDouble(required(parent, key, path), path + "." + key);
  if (value <= 0.0)
  {
    fail(path + "." + key, "must be > 0, got " + std::to_string(value));
  }
  return value;
}

void readScenario(const YAML::Node& node, Design* design)
{
  if (!node.IsDefined() || node.IsNull())
  {
    return;
  }
  ScenarioInfo& scenario = design->scenario;
  const int robot_count = design->robotCount();
  if (node["initial_poses"])
  {
    const Matrix poses = readMatrix(node["initial_poses"], robot_count, 3, "scenario.initial_poses");
    for (int i = 0; i < robot_count; ++i)
    {
      scenario.initial_poses.push_back(Pose2D{poses(i, 0), poses(i, 1), poses(i, 2)});
    }
  }
  if (node["schedule"])
  {
    const YAML::Node schedule = node["schedule"];
    if (!schedule.IsSequence())
    {
      fail("scenario.schedule", "expected a list of {t, shape, heading}");
    }
    double previous_time = -INFINITY;
    for (std::size_t i = 0; i < schedule.size(); ++i)
    {
      const std::string path = "scenario.schedule[" + std::to_string(i) + "]";
      ScheduleEntry entry;
      entry.time = toFiniteDouble(required(schedule[i], "t", path), path + ".t");
      if (entry.time < previous_time)
      {
        fail(path + ".t", "schedule times must not decrease");
      }
      previous_time = entry.time;
      if (schedule[i]["shape"])
      {
        entry.shape = toString(schedule[i]["shape"], path + ".shape");
        if (!design->shapes.count(*entry.shape))
        {
          fail(path + ".shape", "unknown shape '" + *entry.shape + "'");
        }
      }
      if (schedule[i]["heading"])
      {
        entry.heading = toFiniteDouble(schedule[i]["heading"], path + ".heading");
      }
      if (!entry.shape && !entry.heading)
      {
        fail(path, "an entry needs a shape, a heading or both");
      }
      scenario.schedule.push_back(entry);
    }
  }
  if (node["duration"])
  {
    scenario.duration = toFiniteDouble(node["duration"], "scenario.duration");
  }
  if (node["settle_time"])
  {
    scenario.settle_time = toFiniteDouble(node["settle_time"], "scenario.settle_time");
  }
}

void parse(const YAML::Node& root, Design* design)
{
  if (!root.IsMap())
  {
    fail("", "the document is not a map");
  }
  if (root["format_version"] && root["format_version"].as<int>() != 1)
  {
    fail("format_version", "only version 1 is understood");
  }
  design->name = toString(required(root, "name", ""), "name");
  const YAML::Node robots = required(root, "robots", "");
  if (!robots.IsSequence() || robots.size() < 1)
  {
    fail("robots", "expected a non-empty list of names");
  }
  std::set<std::string> unique;
  for (std::size_t i = 0; i < robots.size(); ++i)
  {
    design->robots.push_back(toString(robots[i], "robots[" + std::to_string(i) + "]"));
    if (!unique.insert(design->robots.back()).second)
    {
      fail("robots", "duplicate robot '" + design->robots.back() + "'");
    }
  }
  const int robot_count = design->robotCount();
  design->nominal_speed = positive(root, "nominal_speed", "");
  design->path_heading = toFiniteDouble(required(root, "path_heading", ""), "path_heading");

  const YAML::Node functions = required(root, "platoon_functions", "");
  design->H = readMatrixRows(required(functions, "H", "platoon_functions"), 3 * robot_count, "platoon_functions.H");
  const int k = design->functionCount();
  const int n = design->stateCount();
  const int r = design->measurementCount();

  const YAML::Node shapes = required(root, "shapes", "");
  if (!shapes.IsMap() || shapes.size() == 0)
  {
    fail("shapes", "expected a non-empty map name -> offsets");
  }
  for (const auto& item : shapes)
  {
    const std::string name = item.first.as<std::string>();
    design->shape_names.push_back(name);
    design->shapes[name] = readMatrix(item.second, robot_count, 2, "shapes." + name);
  }

  const YAML::Node limits = required(root, "limits", "");
  design->limits.max_linear_speed = positive(limits, "max_linear_speed", "limits");
  design->limits.max_angular_speed = positive(limits, "max_angular_speed", "limits");
  design->limits.max_linear_acceleration = positive(limits, "max_linear_acceleration", "limits");
  design->limits.max_angular_acceleration = positive(limits, "max_angular_acceleration", "limits");

  if (root["states"] && root["states"].size() != static_cast<std::size_t>(n))
  {
    fail("states", "expected " + std::to_string(n) + " names (N + k), got " + std::to_string(root["states"].size()));
  }
  design->A = readMatrix(required(root, "A", ""), n, n, "A");
  design->F = readMatrix(required(root, "F", ""), 2 * robot_count, n, "F");
  const YAML::Node b = required(root, "B", "");
  const YAML::Node c = required(root, "C", "");
  const YAML::Node observers = required(root, "observers", "");
  for (int i = 0; i < robot_count; ++i)
  {
    const std::string& robot = design->robots[i];
    design->B.push_back(readMatrix(required(b, robot, "B"), n, 2, "B." + robot));
    Matrix ci = readMatrix(required(c, robot, "C"), r, n, "C." + robot);
    // The runtime builds y_i = [theta_bar_i; h] directly, so C_i must be that selector.
    Matrix expected = Matrix::Zero(r, n);
    expected(0, i) = 1.0;
    expected.block(1, robot_count, k, k).setIdentity();
    if ((ci - expected).cwiseAbs().maxCoeff() > 1e-12)
    {
      fail("C." + robot, "must select (theta_bar_" + std::to_string(i + 1) + ", h_1..h_k) from S");
    }
    design->C.push_back(ci);

    const std::string path = "observers." + robot;
    const YAML::Node obs = required(observers, robot, "observers");
    ObserverGains gains;
    const YAML::Node order = required(obs, "order", path);
    gains.order = order.as<int>(-1);
    if (gains.order < 0)
    {
      fail(path + ".order", "expected an integer >= 0");
    }
    const int p = gains.order;
    gains.E = readMatrix(required(obs, "E", path), p, p, path + ".E");
    gains.L = readMatrix(required(obs, "L", path), p, n, path + ".L");
    gains.G = readMatrix(required(obs, "G", path), p, r, path + ".G");
    gains.K = readMatrix(required(obs, "K", path), 2, p, path + ".K");
    gains.W = readMatrix(required(obs, "W", path), 2, r, path + ".W");
    if (p > 0 && gains.E.eigenvalues().real().maxCoeff() >= 0.0)
    {
      fail(path + ".E", "is not Hurwitz");
    }
    design->observers.push_back(gains);
  }
  readScenario(root["scenario"], design);
}
}  // namespace

int Design::robotIndex(const std::string& robot) const
{
  for (std::size_t i = 0; i < robots.size(); ++i)
  {
    if (robots[i] == robot)
    {
      return static_cast<int>(i);
    }
  }
  return -1;
}

bool parseDesign(const std::string& yaml_text, Design* design, std::string* error)
{
  *design = Design();
  try
  {
    parse(YAML::Load(yaml_text), design);
  }
  catch (const DesignError& e)
  {
    *error = e.message;
    return false;
  }
  catch (const YAML::Exception& e)
  {
    *error = std::string("design file: YAML error: ") + e.what();
    return false;
  }
  return true;
}

bool loadDesignFile(const std::string& path, Design* design, std::string* error)
{
  std::ifstream file(path);
  if (!file)
  {
    *error = "design file: cannot open '" + path + "'";
    return false;
  }
  std::stringstream text;
  text << file.rdbuf();
  return parseDesign(text.str(), design, error);
}

bool checkRobotsMatch(const Design& design, const std::vector<std::string>& robots, std::string* error)
{
  if (robots == design.robots)
  {
    return true;
  }
  std::ostringstream message;
  message << "the design '" << design.name << "' is for robots [";
  for (std::size_t i = 0; i < design.robots.size(); ++i)
  {
    message << (i ? ", " : "") << design.robots[i];
  }
  message << "] but the launched robots are [";
  for (std::size_t i = 0; i < robots.size(); ++i)
  {
    message << (i ? ", " : "") << robots[i];
  }
  message << "]";
  *error = message.str();
  return false;
}

}  // namespace formation_control
