#include <observer_design/spec.h>

#include "yaml_reader.h"

#include <formation_design/design_file.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <regex>
#include <sstream>

namespace observer_design
{
using internal::indexPath;
using internal::joinPath;
using internal::seeDocument;
using internal::YamlReader;

const char* toString(ControllerMethod method)
{
  switch (method)
  {
    case ControllerMethod::LQR:
      return "lqr";
    case ControllerMethod::POLES:
      return "poles";
    case ControllerMethod::GIVEN:
      return "given";
  }
  return "?";
}

const char* toString(ObserverMethod method)
{
  switch (method)
  {
    case ObserverMethod::AUTO:
      return "auto";
    case ObserverMethod::EXACT:
      return "exact";
    case ObserverMethod::APPROXIMATE:
      return "approximate";
    case ObserverMethod::GIVEN:
      return "given";
  }
  return "?";
}

int FormationSpec::numFunctions() const
{
  if (platoon_functions.generated)
  {
    return 2 * numRobots() - 1;
  }
  return static_cast<int>(platoon_functions.H.rows());
}

std::string SpecParseResult::errorText() const
{
  std::string text;
  for (const auto& error : errors)
  {
    text += error + "\n";
  }
  return text;
}

bool parseGivenObserversNode(const YAML::Node& root, const FormationSpec& spec, const std::string& path_prefix,
                             std::vector<GivenObserver>* observers, std::vector<std::string>* errors);

namespace
{
bool readFile(const std::string& path, std::string* content, std::string* error)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    *error = path + ": cannot open file for reading";
    return false;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad())
  {
    *error = path + ": read error";
    return false;
  }
  *content = buffer.str();
  return true;
}

std::string directoryOf(const std::string& path)
{
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos)
  {
    return ".";
  }
  return slash == 0 ? "/" : path.substr(0, slash);
}

bool loadYaml(const std::string& text, const std::string& what, YAML::Node* root, std::vector<std::string>* errors)
{
  try
  {
    *root = YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    errors->push_back(what + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": " + e.msg + seeDocument(SPEC_FORMAT_DOCUMENT));
    return false;
  }
  return true;
}

/// Reads a tree given as [[i, j], ...] with robot indices (0-based) or names.
bool readTreeEdges(YamlReader& reader, const YAML::Node& node, const std::string& path,
                   const std::vector<std::string>& robots, std::vector<std::array<int, 2>>* edges)
{
  const int n = static_cast<int>(robots.size());
  if (!node.IsSequence())
  {
    reader.fail(path, node, "must be chain, star or a list of edges [[i, j], ...]");
    return false;
  }
  if (static_cast<int>(node.size()) != n - 1)
  {
    reader.fail(path, node,
                "a spanning tree of " + std::to_string(n) + " robots has exactly " + std::to_string(n - 1) +
                    " edges, this list has " + std::to_string(node.size()));
    return false;
  }
  bool ok = true;
  std::vector<std::array<int, 2>> result;
  for (size_t e = 0; e < node.size(); ++e)
  {
    const std::string edge_path = indexPath(path, e);
    const YAML::Node edge = node[e];
    if (!edge.IsSequence() || edge.size() != 2)
    {
      reader.fail(edge_path, edge, "an edge is a pair [i, j] of robot indices (0-based) or robot names");
      ok = false;
      continue;
    }
    std::array<int, 2> ends{-1, -1};
    for (size_t s = 0; s < 2; ++s)
    {
      const YAML::Node end = edge[s];
      int index = -1;
      if (end.IsScalar())
      {
        const auto name = std::find(robots.begin(), robots.end(), end.Scalar());
        if (name != robots.end())
        {
          index = static_cast<int>(name - robots.begin());
        }
        else if (!YAML::convert<int>::decode(end, index))
        {
          index = -2;
        }
      }
      if (index == -2 || !end.IsScalar())
      {
        reader.fail(indexPath(edge_path, s), end, "must be a robot index (0-based) or a robot name");
        ok = false;
      }
      else if (index < 0 || index >= n)
      {
        reader.fail(indexPath(edge_path, s), end,
                    "robot index out of range 0.." + std::to_string(n - 1) + " (indices are 0-based)");
        ok = false;
      }
      ends[s] = index;
    }
    if (ok && ends[0] == ends[1])
    {
      reader.fail(edge_path, edge, "an edge must join two different robots");
      ok = false;
    }
    result.push_back(ends);
  }
  if (!ok)
  {
    return false;
  }
  // Union-find: N - 1 edges without a cycle span all N robots.
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> root = [&](int i) { return parent[i] == i ? i : parent[i] = root(parent[i]); };
  for (size_t e = 0; e < result.size(); ++e)
  {
    const int a = root(result[e][0]);
    const int b = root(result[e][1]);
    if (a == b)
    {
      reader.fail(indexPath(path, e), node[e],
                  "closes a cycle, so the edges do not form a spanning tree (some robot is left unconnected)");
      return false;
    }
    parent[a] = b;
  }
  *edges = result;
  return true;
}

std::vector<std::array<int, 2>> chainEdges(int n)
{
  std::vector<std::array<int, 2>> edges;
  for (int i = 0; i + 1 < n; ++i)
  {
    edges.push_back({i, i + 1});
  }
  return edges;
}

std::vector<std::array<int, 2>> starEdges(int n)
{
  std::vector<std::array<int, 2>> edges;
  for (int i = 1; i < n; ++i)
  {
    edges.push_back({0, i});
  }
  return edges;
}

void parsePlatoon(YamlReader& reader, const YAML::Node& node, FormationSpec* spec)
{
  const std::string path = "platoon_functions";
  if (!reader.checkMap(node, path, {"tree", "alpha", "beta", "H"}))
  {
    return;
  }
  PlatoonFunctions& pf = spec->platoon_functions;
  const int n = spec->numRobots();
  if (node["H"])
  {
    pf.generated = false;
    pf.tree.clear();
    for (const char* key : {"tree", "alpha", "beta"})
    {
      if (node[key])
      {
        reader.fail(joinPath(path, key), node[key],
                    "cannot be combined with an explicit H (either tree/alpha/beta or H)");
      }
    }
    Matrix h;
    if (reader.readMatrix(node["H"], joinPath(path, "H"), -1, 3 * n, &h))
    {
      if (h.rows() == 0)
      {
        reader.fail(joinPath(path, "H"), node["H"], "must have at least one row (k >= 1 platoon functions)");
      }
      pf.H = h;
    }
    return;
  }
  pf.generated = true;
  if (n < 2)
  {
    reader.failPlain(path, "generated platoon functions need at least 2 robots");
    return;
  }
  if (!node["tree"])
  {
    reader.missing(joinPath(path, "tree"), "chain | star | [[i, j], ...]");
  }
  else if (node["tree"].IsScalar())
  {
    const std::string tree = node["tree"].Scalar();
    if (tree == "chain")
    {
      pf.tree = "chain";
      pf.edges = chainEdges(n);
    }
    else if (tree == "star")
    {
      pf.tree = "star";
      pf.edges = starEdges(n);
    }
    else
    {
      reader.fail(joinPath(path, "tree"), node["tree"], "must be chain, star or a list of edges [[i, j], ...]");
    }
  }
  else if (readTreeEdges(reader, node["tree"], joinPath(path, "tree"), spec->robots, &pf.edges))
  {
    pf.tree = "edges";
  }
  pf.alpha = 0.0;
  if (node["alpha"])
  {
    reader.readNumber(node["alpha"], joinPath(path, "alpha"), &pf.alpha);
  }
  // beta <= 0 is well-formed but infeasible (the observers' invariant zero -a/beta is then unstable); the
  // design stage rejects it with the infeasible exit code and that reason.
  if (!node["beta"])
  {
    reader.missing(joinPath(path, "beta"), "cross-track look-ahead [m] > 0");
  }
  else
  {
    reader.readNumber(node["beta"], joinPath(path, "beta"), &pf.beta);
  }
}

void parseShapes(YamlReader& reader, const YAML::Node& node, FormationSpec* spec)
{
  const std::string path = "shapes";
  if (!node.IsMap() || node.size() == 0)
  {
    reader.fail(path, node, "must be a non-empty map: shape name -> N offsets [[p, q], ...]");
    return;
  }
  std::vector<std::string> names;
  for (const auto& entry : node)
  {
    names.push_back(entry.first.IsScalar() ? entry.first.Scalar() : "");
  }
  if (!reader.checkMap(node, path, names))
  {
    return;
  }
  const int n = spec->numRobots();
  for (const auto& entry : node)
  {
    Shape shape;
    shape.name = entry.first.Scalar();
    const std::string shape_path = joinPath(path, shape.name);
    Matrix offsets;
    if (!reader.readMatrix(entry.second, shape_path, -1, 2, &offsets))
    {
      continue;
    }
    if (offsets.rows() != n)
    {
      reader.fail(shape_path, entry.second,
                  "must have one offset [p, q] per robot: " + std::to_string(n) + " expected, " +
                      std::to_string(offsets.rows()) + " given");
      continue;
    }
    shape.offsets = offsets;
    spec->shapes.push_back(shape);
  }
}

void parseController(YamlReader& reader, const YAML::Node& node, bool sizes_known, FormationSpec* spec)
{
  const std::string path = "controller";
  if (!reader.checkMap(node, path, {"method", "q", "r", "poles", "F", "expected_poles"}))
  {
    return;
  }
  ControllerSpec& c = spec->controller;
  if (!node["method"])
  {
    reader.missing(joinPath(path, "method"), "lqr | poles | given");
    return;
  }
  const std::string method = node["method"].IsScalar() ? node["method"].Scalar() : "";
  if (method == "lqr")
  {
    c.method = ControllerMethod::LQR;
  }
  else if (method == "poles")
  {
    c.method = ControllerMethod::POLES;
  }
  else if (method == "given")
  {
    c.method = ControllerMethod::GIVEN;
  }
  else
  {
    reader.fail(joinPath(path, "method"), node["method"], "must be lqr, poles or given");
    return;
  }
  const auto only_with = [&](const char* key, ControllerMethod owner) {
    if (node[key] && c.method != owner)
    {
      reader.fail(joinPath(path, key), node[key],
                  std::string("is only used with method: ") + toString(owner) + " (method is " + method + ")");
    }
  };
  only_with("q", ControllerMethod::LQR);
  only_with("r", ControllerMethod::LQR);
  only_with("poles", ControllerMethod::POLES);
  only_with("F", ControllerMethod::GIVEN);

  const int n_robots = spec->numRobots();
  const int n = sizes_known ? spec->stateDimension() : -1;
  if (c.method == ControllerMethod::LQR)
  {
    const auto non_negative = [](double v) { return v >= 0.0; };
    const auto positive = [](double v) { return v > 0.0; };
    c.q_diagonal = Vector::Ones(std::max(n, 0));
    const YAML::Node q = node["q"];
    if (q && q.IsScalar())
    {
      double value = 1.0;
      if (reader.readNumberWith(q, joinPath(path, "q"), &value, non_negative, "must be >= 0 (state weight)"))
      {
        c.q_diagonal = Vector::Constant(std::max(n, 0), value);
      }
    }
    else if (q)
    {
      if (!q.IsSequence() || (n >= 0 && static_cast<int>(q.size()) != n))
      {
        reader.fail(joinPath(path, "q"), q,
                    "must be a scalar or a list of n = " + std::to_string(n) + " state weights >= 0");
      }
      else
      {
        c.q_diagonal = Vector::Ones(static_cast<Eigen::Index>(q.size()));
        for (size_t i = 0; i < q.size(); ++i)
        {
          reader.readNumberWith(q[i], indexPath(joinPath(path, "q"), i), &c.q_diagonal(static_cast<Eigen::Index>(i)),
                                non_negative, "must be >= 0 (state weight)");
        }
      }
    }
    c.r.assign(n_robots, {1.0, 1.0});
    const YAML::Node r = node["r"];
    const std::string r_path = joinPath(path, "r");
    const std::string r_rule = "must be > 0 (input weight; R must be positive definite)";
    if (r && r.IsScalar())
    {
      double value = 1.0;
      if (reader.readNumberWith(r, r_path, &value, positive, r_rule))
      {
        c.r.assign(n_robots, {value, value});
      }
    }
    else if (r && r.IsSequence() && r.size() == 2 && r[0].IsScalar())
    {
      std::array<double, 2> pair{1.0, 1.0};
      const bool ok0 = reader.readNumberWith(r[0], indexPath(r_path, 0), &pair[0], positive, r_rule);
      const bool ok1 = reader.readNumberWith(r[1], indexPath(r_path, 1), &pair[1], positive, r_rule);
      if (ok0 && ok1)
      {
        c.r.assign(n_robots, pair);
      }
    }
    else if (r && r.IsSequence() && static_cast<int>(r.size()) == n_robots)
    {
      for (int i = 0; i < n_robots; ++i)
      {
        Matrix row;
        const std::string row_path = indexPath(r_path, i);
        if (!r[i].IsSequence() || r[i].size() != 2)
        {
          reader.fail(row_path, r[i], "per-robot weights are a pair [r_v, r_omega]");
          continue;
        }
        reader.readNumberWith(r[i][0], indexPath(row_path, 0), &c.r[i][0], positive, r_rule);
        reader.readNumberWith(r[i][1], indexPath(row_path, 1), &c.r[i][1], positive, r_rule);
      }
    }
    else if (r)
    {
      reader.fail(r_path, r,
                  "must be a scalar, a pair [r_v, r_omega] for every robot, or one pair per robot (" +
                      std::to_string(n_robots) + " pairs)");
    }
  }
  else if (c.method == ControllerMethod::POLES)
  {
    if (!node["poles"])
    {
      reader.missing(joinPath(path, "poles"), "n poles, numbers or [re, im] pairs");
    }
    else if (reader.readComplexList(node["poles"], joinPath(path, "poles"), n, &c.poles))
    {
      for (size_t i = 0; i < c.poles.size(); ++i)
      {
        if (c.poles[i].real() >= 0.0)
        {
          reader.fail(indexPath(joinPath(path, "poles"), i), node["poles"][i],
                      "must have a negative real part (the closed loop must be stable)");
        }
      }
    }
  }
  else
  {
    if (!node["F"])
    {
      reader.missing(joinPath(path, "F"), "2N x n matrix, rows (v_bar_1, omega_1, v_bar_2, ...)");
    }
    else
    {
      reader.readMatrix(node["F"], joinPath(path, "F"), 2 * n_robots, n, &c.F);
    }
  }
  if (node["expected_poles"])
  {
    reader.readComplexList(node["expected_poles"], joinPath(path, "expected_poles"), n, &c.expected_poles);
  }
}

void parseObserver(YamlReader& reader, const YAML::Node& node, bool sizes_known, const std::string& base_dir,
                   FormationSpec* spec, bool* io_error)
{
  const std::string path = "observer";
  if (!reader.checkMap(node, path, {"method", "extra_poles", "file", "observers"}))
  {
    return;
  }
  ObserverSpec& o = spec->observer;
  if (node["method"])
  {
    const std::string method = node["method"].IsScalar() ? node["method"].Scalar() : "";
    if (method == "auto")
    {
      o.method = ObserverMethod::AUTO;
    }
    else if (method == "exact")
    {
      o.method = ObserverMethod::EXACT;
    }
    else if (method == "approximate")
    {
      o.method = ObserverMethod::APPROXIMATE;
    }
    else if (method == "given")
    {
      o.method = ObserverMethod::GIVEN;
    }
    else
    {
      reader.fail(joinPath(path, "method"), node["method"], "must be auto, exact, approximate or given");
      return;
    }
  }
  if (node["extra_poles"] &&
      reader.readComplexList(node["extra_poles"], joinPath(path, "extra_poles"), -1, &o.extra_poles))
  {
    for (size_t i = 0; i < o.extra_poles.size(); ++i)
    {
      if (o.extra_poles[i].real() >= 0.0)
      {
        reader.fail(indexPath(joinPath(path, "extra_poles"), i), node["extra_poles"][i],
                    "must have a negative real part (observer poles must be stable)");
      }
    }
  }
  for (const char* key : {"file", "observers"})
  {
    if (node[key] && o.method != ObserverMethod::GIVEN)
    {
      reader.fail(joinPath(path, key), node[key], "is only used with method: given");
    }
  }
  if (o.method != ObserverMethod::GIVEN)
  {
    return;
  }
  if (static_cast<bool>(node["file"]) == static_cast<bool>(node["observers"]))
  {
    reader.failPlain(path,
                     "method: given needs exactly one of `file` (path, relative to the spec) or "
                     "`observers` (inline map robot -> {L, G, K, W, E})");
    return;
  }
  if (!sizes_known)
  {
    return;
  }
  std::vector<std::string> sub_errors;
  if (node["file"])
  {
    std::string file;
    if (!reader.readString(node["file"], joinPath(path, "file"), &file))
    {
      return;
    }
    o.given_source = (file.front() == '/' || base_dir.empty()) ? file : base_dir + "/" + file;
    parseGivenObserversFile(o.given_source, *spec, joinPath(path, "file") + " (" + o.given_source + ")", &o.given,
                            &sub_errors, io_error);
  }
  else
  {
    o.given_source = "inline";
    parseGivenObserversNode(node["observers"], *spec, joinPath(path, "observers"), &o.given, &sub_errors);
  }
  for (const auto& e : sub_errors)
  {
    reader.addRaw(e);
  }
}

void parseLimits(YamlReader& reader, const YAML::Node& node, Limits* limits)
{
  const std::string path = "limits";
  if (!reader.checkMap(
          node, path, {"max_linear_speed", "max_angular_speed", "max_linear_acceleration", "max_angular_acceleration"}))
  {
    return;
  }
  const auto positive = [](double v) { return v > 0.0; };
  const std::pair<const char*, double*> fields[] = {
      {"max_linear_speed", &limits->max_linear_speed},
      {"max_angular_speed", &limits->max_angular_speed},
      {"max_linear_acceleration", &limits->max_linear_acceleration},
      {"max_angular_acceleration", &limits->max_angular_acceleration},
  };
  for (const auto& field : fields)
  {
    if (node[field.first])
    {
      reader.readNumberWith(node[field.first], joinPath(path, field.first), field.second, positive,
                            "must be > 0 (a limit of zero or less would stop the robots)");
    }
  }
}

void checkScenario(YamlReader& reader, const YAML::Node& node, const FormationSpec& spec)
{
  const std::string path = "scenario";
  if (!node.IsMap())
  {
    reader.fail(path, node, "must be a map (its content is free, but it is read by launch files and tests)");
    return;
  }
  reader.checkAllFinite(node, path);
  const YAML::Node schedule = node["schedule"];
  if (schedule)
  {
    if (!schedule.IsSequence())
    {
      reader.fail(joinPath(path, "schedule"), schedule, "must be a list of {t, shape, heading} entries");
    }
    else
    {
      for (size_t i = 0; i < schedule.size(); ++i)
      {
        const std::string entry_path = indexPath(joinPath(path, "schedule"), i);
        const YAML::Node shape = schedule[i]["shape"];
        if (schedule[i].IsMap() && shape)
        {
          const bool known = shape.IsScalar() && std::any_of(spec.shapes.begin(), spec.shapes.end(),
                                                             [&](const Shape& s) { return s.name == shape.Scalar(); });
          if (!known)
          {
            std::string names;
            for (const auto& s : spec.shapes)
            {
              names += (names.empty() ? "" : ", ") + s.name;
            }
            reader.fail(joinPath(entry_path, "shape"), shape, "names no shape of this spec (shapes: " + names + ")");
          }
        }
      }
    }
  }
  const YAML::Node poses = node["initial_poses"];
  if (poses)
  {
    Matrix m;
    if (reader.readMatrix(poses, joinPath(path, "initial_poses"), -1, 3, &m) && m.rows() != spec.numRobots())
    {
      reader.fail(joinPath(path, "initial_poses"), poses,
                  "must have one pose [x, y, theta] per robot: " + std::to_string(spec.numRobots()) + " expected");
    }
  }
}

}  // namespace

bool parseGivenObserversNode(const YAML::Node& root, const FormationSpec& spec, const std::string& path_prefix,
                             std::vector<GivenObserver>* observers, std::vector<std::string>* errors)
{
  std::vector<std::string> local_errors;
  YamlReader reader(&local_errors, SPEC_FORMAT_DOCUMENT);
  const int n = spec.stateDimension();
  const int r = 1 + spec.numFunctions();
  std::vector<GivenObserver> result(spec.numRobots());
  if (reader.checkMap(root, path_prefix, spec.robots))
  {
    for (int i = 0; i < spec.numRobots(); ++i)
    {
      const std::string robot_path = joinPath(path_prefix, spec.robots[i]);
      const YAML::Node entry = root[spec.robots[i]];
      if (!entry)
      {
        reader.missing(robot_path, "every robot needs its observer {L, G, K, W}");
        continue;
      }
      if (!reader.checkMap(entry, robot_path, {"E", "L", "G", "K", "W"}))
      {
        continue;
      }
      for (const char* key : {"L", "G", "K", "W"})
      {
        if (!entry[key])
        {
          reader.missing(joinPath(robot_path, key), "observer matrix");
        }
      }
      if (!entry["L"] || !entry["G"] || !entry["K"] || !entry["W"])
      {
        continue;
      }
      GivenObserver& o = result[i];
      if (!reader.readMatrix(entry["L"], joinPath(robot_path, "L"), -1, n, &o.L))
      {
        continue;
      }
      const int p = static_cast<int>(o.L.rows());
      reader.readMatrix(entry["G"], joinPath(robot_path, "G"), p, r, &o.G);
      reader.readMatrix(entry["K"], joinPath(robot_path, "K"), 2, p, &o.K);
      reader.readMatrix(entry["W"], joinPath(robot_path, "W"), 2, r, &o.W);
      if (entry["E"])
      {
        o.has_E = reader.readMatrix(entry["E"], joinPath(robot_path, "E"), p, p, &o.E);
      }
    }
  }
  // Prefix messages are already complete; hand them over unchanged.
  errors->insert(errors->end(), local_errors.begin(), local_errors.end());
  if (!local_errors.empty())
  {
    return false;
  }
  *observers = result;
  return true;
}

bool parseGivenObserversFile(const std::string& path, const FormationSpec& spec, const std::string& path_prefix,
                             std::vector<GivenObserver>* observers, std::vector<std::string>* errors, bool* io_error)
{
  std::string text;
  std::string error;
  if (!readFile(path, &text, &error))
  {
    errors->push_back(path_prefix + ": " + error + seeDocument(SPEC_FORMAT_DOCUMENT));
    *io_error = true;
    return false;
  }
  YAML::Node root;
  if (!loadYaml(text, path_prefix, &root, errors))
  {
    return false;
  }
  return parseGivenObserversNode(root, spec, path_prefix, observers, errors);
}

SpecParseResult parseSpecText(const std::string& yaml_text, const std::string& base_dir)
{
  SpecParseResult result;
  result.status = SpecStatus::INVALID;
  YAML::Node root;
  if (!loadYaml(yaml_text, "spec", &root, &result.errors))
  {
    return result;
  }
  YamlReader reader(&result.errors, SPEC_FORMAT_DOCUMENT);
  if (!reader.checkMap(root, "",
                       {"name", "robots", "nominal_speed", "path_heading", "platoon_functions", "shapes", "controller",
                        "observer", "limits", "scenario"}))
  {
    return result;
  }
  FormationSpec& spec = result.spec;
  for (const char* key : {"name", "robots", "nominal_speed", "platoon_functions", "shapes", "controller"})
  {
    if (!root[key])
    {
      reader.missing(key, "every spec has it");
    }
  }
  if (root["name"])
  {
    reader.readString(root["name"], "name", &spec.name);
  }
  bool robots_ok = false;
  if (root["robots"])
  {
    const YAML::Node robots = root["robots"];
    if (!robots.IsSequence() || robots.size() == 0)
    {
      reader.fail("robots", robots, "must be a non-empty list of robot names");
    }
    else
    {
      robots_ok = true;
      static const std::regex ROS_NAME("[A-Za-z][A-Za-z0-9_]*");
      for (size_t i = 0; i < robots.size(); ++i)
      {
        std::string name;
        if (!reader.readString(robots[i], indexPath("robots", i), &name))
        {
          robots_ok = false;
          continue;
        }
        if (!std::regex_match(name, ROS_NAME))
        {
          reader.fail(indexPath("robots", i), robots[i],
                      "must be a valid ROS name (a letter, then letters, digits or '_'), since it is the robot's "
                      "namespace");
          robots_ok = false;
        }
        const auto previous = std::find(spec.robots.begin(), spec.robots.end(), name);
        if (previous != spec.robots.end())
        {
          reader.fail(indexPath("robots", i), robots[i],
                      "duplicate robot name (also robots[" + std::to_string(previous - spec.robots.begin()) + "])");
          robots_ok = false;
        }
        spec.robots.push_back(name);
      }
    }
  }
  if (root["nominal_speed"])
  {
    reader.readNumberWith(
        root["nominal_speed"], "nominal_speed", &spec.nominal_speed, [](double v) { return v > 0.0; },
        "must be > 0 (linearisation speed a [m/s]; at a = 0 the formation is uncontrollable)");
  }
  if (root["path_heading"])
  {
    reader.readNumber(root["path_heading"], "path_heading", &spec.path_heading);
  }
  bool sizes_known = false;
  if (robots_ok && root["platoon_functions"])
  {
    const size_t before = reader.errorCount();
    parsePlatoon(reader, root["platoon_functions"], &spec);
    sizes_known = reader.errorCount() == before;
  }
  if (robots_ok && root["shapes"])
  {
    parseShapes(reader, root["shapes"], &spec);
  }
  if (robots_ok && root["controller"])
  {
    parseController(reader, root["controller"], sizes_known, &spec);
  }
  bool io_error = false;
  if (robots_ok && root["observer"])
  {
    parseObserver(reader, root["observer"], sizes_known, base_dir, &spec, &io_error);
  }
  if (root["limits"])
  {
    parseLimits(reader, root["limits"], &spec.limits);
  }
  if (root["scenario"])
  {
    checkScenario(reader, root["scenario"], spec);
    YAML::Emitter emitter;
    emitter << root["scenario"];
    spec.scenario_yaml = emitter.c_str();
    if (robots_ok && result.errors.empty())
    {
      // The one scenario reader (formation_design): the track, the schedule's rules, the world.
      try
      {
        spec.scenario = formation_design::parseFormationBasics(yaml_text).scenario;
      }
      catch (const formation_design::DesignFileError& e)
      {
        result.errors.push_back(e.what());
      }
    }
  }
  if (result.errors.empty())
  {
    result.status = SpecStatus::OK;
  }
  else
  {
    result.status = io_error ? SpecStatus::IO_ERROR : SpecStatus::INVALID;
  }
  return result;
}

SpecParseResult parseSpecFile(const std::string& path)
{
  std::string text;
  std::string error;
  if (!readFile(path, &text, &error))
  {
    SpecParseResult result;
    result.status = SpecStatus::IO_ERROR;
    result.errors.push_back(error + seeDocument(SPEC_FORMAT_DOCUMENT));
    return result;
  }
  SpecParseResult result = parseSpecText(text, directoryOf(path));
  result.spec.source_path = path;
  return result;
}

}  // namespace observer_design
