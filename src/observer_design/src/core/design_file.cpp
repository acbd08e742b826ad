#include <observer_design/design_file.h>

#include "yaml_reader.h"

#include <yaml-cpp/yaml.h>

#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <tuple>

namespace observer_design
{
using internal::formatDouble;
using internal::indexPath;
using internal::joinPath;
using internal::YamlReader;

int Design::robotIndex(const std::string& robot) const
{
  for (size_t i = 0; i < robots.size(); ++i)
  {
    if (robots[i] == robot)
    {
      return static_cast<int>(i);
    }
  }
  return -1;
}

namespace
{
void emitMatrix(YAML::Emitter& out, const Matrix& m)
{
  if (m.rows() == 0)
  {
    out << YAML::Flow << YAML::BeginSeq << YAML::EndSeq;
    return;
  }
  out << YAML::BeginSeq;
  for (int i = 0; i < m.rows(); ++i)
  {
    out << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < m.cols(); ++j)
    {
      out << formatDouble(m(i, j));
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

void emitComplexList(YAML::Emitter& out, const ComplexVector& values)
{
  if (values.size() == 0)
  {
    out << YAML::Flow << YAML::BeginSeq << YAML::EndSeq;
    return;
  }
  out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < values.size(); ++i)
  {
    out << YAML::Flow << YAML::BeginSeq << formatDouble(values(i).real()) << formatDouble(values(i).imag())
        << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

void emitStringList(YAML::Emitter& out, const std::vector<std::string>& values)
{
  out << YAML::Flow << YAML::BeginSeq;
  for (const auto& v : values)
  {
    out << v;
  }
  out << YAML::EndSeq;
}

}  // namespace

std::string designToYaml(const Design& d)
{
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::BeginMap;
  out << YAML::Key << "format_version" << YAML::Value << d.format_version;
  out << YAML::Key << "name" << YAML::Value << d.name;
  out << YAML::Key << "robots" << YAML::Value;
  emitStringList(out, d.robots);
  out << YAML::Key << "nominal_speed" << YAML::Value << formatDouble(d.nominal_speed);
  out << YAML::Key << "path_heading" << YAML::Value << formatDouble(d.path_heading);

  const PlatoonFunctions& pf = d.platoon_functions;
  out << YAML::Key << "platoon_functions" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "kind" << YAML::Value << (pf.generated ? "generated" : "explicit");
  if (pf.generated)
  {
    out << YAML::Key << "tree" << YAML::Value;
    if (pf.tree == "edges")
    {
      out << YAML::Flow << YAML::BeginSeq;
      for (const auto& e : pf.edges)
      {
        out << YAML::Flow << YAML::BeginSeq << e[0] << e[1] << YAML::EndSeq;
      }
      out << YAML::EndSeq;
    }
    else
    {
      out << pf.tree;
    }
    out << YAML::Key << "alpha" << YAML::Value << formatDouble(pf.alpha);
    out << YAML::Key << "beta" << YAML::Value << formatDouble(pf.beta);
  }
  out << YAML::Key << "H" << YAML::Value;
  emitMatrix(out, pf.H);
  out << YAML::EndMap;

  out << YAML::Key << "shapes" << YAML::Value << YAML::BeginMap;
  for (const auto& shape : d.shapes)
  {
    out << YAML::Key << shape.name << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& offset : shape.offsets)
    {
      out << YAML::Flow << YAML::BeginSeq << formatDouble(offset[0]) << formatDouble(offset[1]) << YAML::EndSeq;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;

  out << YAML::Key << "limits" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "max_linear_speed" << YAML::Value << formatDouble(d.limits.max_linear_speed);
  out << YAML::Key << "max_angular_speed" << YAML::Value << formatDouble(d.limits.max_angular_speed);
  out << YAML::Key << "max_linear_acceleration" << YAML::Value << formatDouble(d.limits.max_linear_acceleration);
  out << YAML::Key << "max_angular_acceleration" << YAML::Value << formatDouble(d.limits.max_angular_acceleration);
  out << YAML::EndMap;

  out << YAML::Key << "states" << YAML::Value;
  emitStringList(out, d.states);
  out << YAML::Key << "A" << YAML::Value;
  emitMatrix(out, d.A);
  out << YAML::Key << "B" << YAML::Value << YAML::BeginMap;
  for (int i = 0; i < d.numRobots(); ++i)
  {
    out << YAML::Key << d.robots[i] << YAML::Value;
    emitMatrix(out, d.B[i]);
  }
  out << YAML::EndMap;
  out << YAML::Key << "C" << YAML::Value << YAML::BeginMap;
  for (int i = 0; i < d.numRobots(); ++i)
  {
    out << YAML::Key << d.robots[i] << YAML::Value;
    emitMatrix(out, d.C[i]);
  }
  out << YAML::EndMap;
  out << YAML::Key << "F" << YAML::Value;
  emitMatrix(out, d.F);

  out << YAML::Key << "observers" << YAML::Value << YAML::BeginMap;
  for (int i = 0; i < d.numRobots(); ++i)
  {
    const ObserverDesign& o = d.observers[i];
    out << YAML::Key << d.robots[i] << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "order" << YAML::Value << o.order;
    out << YAML::Key << "method" << YAML::Value << o.method;
    out << YAML::Key << "exact" << YAML::Value << o.exact;
    const std::pair<const char*, const Matrix*> matrices[] = {
        {"E", &o.E}, {"L", &o.L}, {"G", &o.G}, {"K", &o.K}, {"W", &o.W}};
    for (const auto& m : matrices)
    {
      out << YAML::Key << m.first << YAML::Value;
      emitMatrix(out, *m.second);
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;

  const Verification& v = d.verification;
  out << YAML::Key << "verification" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "exact" << YAML::Value << v.exact;
  out << YAML::Key << "closed_loop_eigenvalues" << YAML::Value;
  emitComplexList(out, v.closed_loop_eigenvalues);
  out << YAML::Key << "spectral_abscissa" << YAML::Value << formatDouble(v.spectral_abscissa);
  out << YAML::Key << "controller_eigenvalues" << YAML::Value;
  emitComplexList(out, v.controller_eigenvalues);
  out << YAML::Key << "per_robot" << YAML::Value << YAML::BeginMap;
  for (int i = 0; i < d.numRobots() && i < static_cast<int>(v.per_robot.size()); ++i)
  {
    const RobotVerification& r = v.per_robot[i];
    out << YAML::Key << d.robots[i] << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "residual_20" << YAML::Value << formatDouble(r.residual_20);
    out << YAML::Key << "residual_21" << YAML::Value << formatDouble(r.residual_21);
    out << YAML::Key << "residual_22" << YAML::Value << formatDouble(r.residual_22);
    out << YAML::Key << "observer_poles" << YAML::Value;
    emitComplexList(out, r.observer_poles);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  out << YAML::EndMap;

  if (!d.scenario_yaml.empty())
  {
    out << YAML::Key << "scenario" << YAML::Value << YAML::Load(d.scenario_yaml);
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

namespace
{
/// Required-key access that records a missing key and returns an undefined node.
YAML::Node require(YamlReader& reader, const YAML::Node& map, const std::string& path, const std::string& key)
{
  if (!map.IsMap())
  {
    return YAML::Node(YAML::NodeType::Undefined);
  }
  const YAML::Node node = map[key];
  if (!node)
  {
    reader.missing(joinPath(path, key), "required by docs/design_file.md");
  }
  return node;
}

bool readComplexPairs(YamlReader& reader, const YAML::Node& node, const std::string& path, ComplexVector* out)
{
  std::vector<std::complex<double>> values;
  if (!node || !reader.readComplexList(node, path, -1, &values))
  {
    return false;
  }
  *out = ComplexVector(values.size());
  for (size_t i = 0; i < values.size(); ++i)
  {
    (*out)(i) = values[i];
  }
  return true;
}

/// map robot -> matrix of fixed size, for B and C.
void readRobotMatrices(YamlReader& reader, const YAML::Node& node, const std::string& path,
                       const std::vector<std::string>& robots, int rows, int cols, std::vector<Matrix>* out)
{
  out->assign(robots.size(), Matrix());
  if (!node)
  {
    return;
  }
  if (!node.IsMap())
  {
    reader.fail(path, node, "must be a map robot -> matrix");
    return;
  }
  for (size_t i = 0; i < robots.size(); ++i)
  {
    const YAML::Node m = require(reader, node, path, robots[i]);
    if (m)
    {
      reader.readMatrix(m, joinPath(path, robots[i]), rows, cols, &(*out)[i]);
    }
  }
}

}  // namespace

Design parseDesign(const std::string& yaml_text)
{
  std::vector<std::string> errors;
  YamlReader reader(&errors);
  YAML::Node root;
  try
  {
    root = YAML::Load(yaml_text);
  }
  catch (const YAML::Exception& e)
  {
    throw DesignFileError("design: malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                          std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!root.IsMap())
  {
    throw DesignFileError("design: the document must be a map (docs/design_file.md)");
  }
  const auto throw_if_errors = [&errors]() {
    if (!errors.empty())
    {
      std::string text = "invalid design file:";
      for (const auto& e : errors)
      {
        text += "\n  " + e;
      }
      throw DesignFileError(text);
    }
  };
  Design d;
  const YAML::Node version = require(reader, root, "", "format_version");
  if (version && reader.readInteger(version, "format_version", &d.format_version) && d.format_version != 1)
  {
    reader.fail("format_version", version, "this reader understands format_version 1 only");
  }
  if (const YAML::Node name = require(reader, root, "", "name"))
  {
    reader.readString(name, "name", &d.name);
  }
  if (const YAML::Node robots = require(reader, root, "", "robots"))
  {
    if (!robots.IsSequence() || robots.size() == 0)
    {
      reader.fail("robots", robots, "must be a non-empty list of names");
    }
    else
    {
      for (size_t i = 0; i < robots.size(); ++i)
      {
        std::string name;
        reader.readString(robots[i], indexPath("robots", i), &name);
        if (d.robotIndex(name) >= 0)
        {
          reader.fail(indexPath("robots", i), robots[i], "duplicate robot name");
        }
        d.robots.push_back(name);
      }
    }
  }
  if (const YAML::Node a = require(reader, root, "", "nominal_speed"))
  {
    reader.readNumberWith(
        a, "nominal_speed", &d.nominal_speed, [](double v) { return v > 0.0; }, "must be > 0");
  }
  if (const YAML::Node b = require(reader, root, "", "path_heading"))
  {
    reader.readNumber(b, "path_heading", &d.path_heading);
  }
  throw_if_errors();
  const int n_robots = d.numRobots();

  const YAML::Node pf = require(reader, root, "", "platoon_functions");
  if (pf)
  {
    std::string kind;
    if (const YAML::Node k = require(reader, pf, "platoon_functions", "kind"))
    {
      reader.readString(k, "platoon_functions.kind", &kind);
      if (!kind.empty() && kind != "generated" && kind != "explicit")
      {
        reader.fail("platoon_functions.kind", k, "must be generated or explicit");
      }
    }
    d.platoon_functions.generated = kind == "generated";
    if (d.platoon_functions.generated)
    {
      const YAML::Node tree = require(reader, pf, "platoon_functions", "tree");
      if (tree && tree.IsScalar())
      {
        d.platoon_functions.tree = tree.Scalar();
      }
      else if (tree && tree.IsSequence())
      {
        d.platoon_functions.tree = "edges";
        for (size_t e = 0; e < tree.size(); ++e)
        {
          std::array<int, 2> edge{0, 0};
          if (tree[e].IsSequence() && tree[e].size() == 2 &&
              reader.readInteger(tree[e][0], indexPath(indexPath("platoon_functions.tree", e), 0), &edge[0]) &&
              reader.readInteger(tree[e][1], indexPath(indexPath("platoon_functions.tree", e), 1), &edge[1]))
          {
            d.platoon_functions.edges.push_back(edge);
          }
        }
      }
      if (const YAML::Node alpha = require(reader, pf, "platoon_functions", "alpha"))
      {
        reader.readNumber(alpha, "platoon_functions.alpha", &d.platoon_functions.alpha);
      }
      if (const YAML::Node beta = require(reader, pf, "platoon_functions", "beta"))
      {
        reader.readNumber(beta, "platoon_functions.beta", &d.platoon_functions.beta);
      }
    }
    if (const YAML::Node h = require(reader, pf, "platoon_functions", "H"))
    {
      reader.readMatrix(h, "platoon_functions.H", -1, 3 * n_robots, &d.platoon_functions.H);
    }
  }
  throw_if_errors();
  const int k = static_cast<int>(d.platoon_functions.H.rows());
  const int n = n_robots + k;
  const int r = 1 + k;

  if (const YAML::Node shapes = require(reader, root, "", "shapes"))
  {
    if (!shapes.IsMap() || shapes.size() == 0)
    {
      reader.fail("shapes", shapes, "must be a non-empty map name -> offsets");
    }
    else
    {
      for (const auto& entry : shapes)
      {
        Shape shape;
        shape.name = entry.first.Scalar();
        Matrix offsets;
        if (reader.readMatrix(entry.second, joinPath("shapes", shape.name), n_robots, 2, &offsets))
        {
          for (int i = 0; i < n_robots; ++i)
          {
            shape.offsets.push_back({offsets(i, 0), offsets(i, 1)});
          }
        }
        d.shapes.push_back(shape);
      }
    }
  }
  if (const YAML::Node limits = require(reader, root, "", "limits"))
  {
    const auto positive = [](double v) { return v > 0.0; };
    const std::pair<const char*, double*> fields[] = {
        {"max_linear_speed", &d.limits.max_linear_speed},
        {"max_angular_speed", &d.limits.max_angular_speed},
        {"max_linear_acceleration", &d.limits.max_linear_acceleration},
        {"max_angular_acceleration", &d.limits.max_angular_acceleration},
    };
    for (const auto& field : fields)
    {
      if (const YAML::Node value = require(reader, limits, "limits", field.first))
      {
        reader.readNumberWith(value, joinPath("limits", field.first), field.second, positive, "must be > 0");
      }
    }
  }
  if (const YAML::Node states = require(reader, root, "", "states"))
  {
    if (!states.IsSequence() || static_cast<int>(states.size()) != n)
    {
      reader.fail("states", states, "must list n = N + k = " + std::to_string(n) + " state names");
    }
    else
    {
      for (size_t i = 0; i < states.size(); ++i)
      {
        std::string name;
        reader.readString(states[i], indexPath("states", i), &name);
        d.states.push_back(name);
      }
    }
  }
  if (const YAML::Node a = require(reader, root, "", "A"))
  {
    reader.readMatrix(a, "A", n, n, &d.A);
  }
  readRobotMatrices(reader, require(reader, root, "", "B"), "B", d.robots, n, 2, &d.B);
  readRobotMatrices(reader, require(reader, root, "", "C"), "C", d.robots, r, n, &d.C);
  if (const YAML::Node f = require(reader, root, "", "F"))
  {
    reader.readMatrix(f, "F", 2 * n_robots, n, &d.F);
  }

  d.observers.assign(n_robots, ObserverDesign());
  const YAML::Node observers = require(reader, root, "", "observers");
  for (int i = 0; i < n_robots && observers; ++i)
  {
    const std::string path = joinPath("observers", d.robots[i]);
    const YAML::Node o = require(reader, observers, "observers", d.robots[i]);
    if (!o)
    {
      continue;
    }
    ObserverDesign& od = d.observers[i];
    const YAML::Node order = require(reader, o, path, "order");
    if (!order || !reader.readInteger(order, joinPath(path, "order"), &od.order))
    {
      continue;
    }
    if (od.order < 0)
    {
      reader.fail(joinPath(path, "order"), order, "must be >= 0");
      continue;
    }
    if (const YAML::Node method = require(reader, o, path, "method"))
    {
      reader.readString(method, joinPath(path, "method"), &od.method);
    }
    if (const YAML::Node exact = require(reader, o, path, "exact"))
    {
      if (!exact.IsScalar() || !YAML::convert<bool>::decode(exact, od.exact))
      {
        reader.fail(joinPath(path, "exact"), exact, "must be true or false");
      }
    }
    const int p = od.order;
    const std::tuple<const char*, Matrix*, int, int> matrices[] = {
        {"E", &od.E, p, p}, {"L", &od.L, p, n}, {"G", &od.G, p, r}, {"K", &od.K, 2, p}, {"W", &od.W, 2, r}};
    for (const auto& m : matrices)
    {
      if (const YAML::Node node = require(reader, o, path, std::get<0>(m)))
      {
        reader.readMatrix(node, joinPath(path, std::get<0>(m)), std::get<2>(m), std::get<3>(m), std::get<1>(m));
      }
    }
  }

  const YAML::Node verification = require(reader, root, "", "verification");
  if (verification)
  {
    Verification& v = d.verification;
    if (const YAML::Node exact = require(reader, verification, "verification", "exact"))
    {
      if (!exact.IsScalar() || !YAML::convert<bool>::decode(exact, v.exact))
      {
        reader.fail("verification.exact", exact, "must be true or false");
      }
    }
    readComplexPairs(reader, require(reader, verification, "verification", "closed_loop_eigenvalues"),
                     "verification.closed_loop_eigenvalues", &v.closed_loop_eigenvalues);
    if (const YAML::Node sa = require(reader, verification, "verification", "spectral_abscissa"))
    {
      reader.readNumber(sa, "verification.spectral_abscissa", &v.spectral_abscissa);
    }
    if (verification["controller_eigenvalues"])
    {
      readComplexPairs(reader, verification["controller_eigenvalues"], "verification.controller_eigenvalues",
                       &v.controller_eigenvalues);
    }
    v.per_robot.assign(n_robots, RobotVerification());
    const YAML::Node per_robot = require(reader, verification, "verification", "per_robot");
    for (int i = 0; i < n_robots && per_robot; ++i)
    {
      const std::string path = joinPath("verification.per_robot", d.robots[i]);
      const YAML::Node entry = require(reader, per_robot, "verification.per_robot", d.robots[i]);
      if (!entry)
      {
        continue;
      }
      const std::pair<const char*, double*> residuals[] = {{"residual_20", &v.per_robot[i].residual_20},
                                                           {"residual_21", &v.per_robot[i].residual_21},
                                                           {"residual_22", &v.per_robot[i].residual_22}};
      for (const auto& field : residuals)
      {
        if (const YAML::Node value = require(reader, entry, path, field.first))
        {
          reader.readNumber(value, joinPath(path, field.first), field.second);
        }
      }
      if (entry["observer_poles"])
      {
        readComplexPairs(reader, entry["observer_poles"], joinPath(path, "observer_poles"),
                         &v.per_robot[i].observer_poles);
      }
    }
  }
  if (root["scenario"])
  {
    YAML::Emitter emitter;
    emitter << root["scenario"];
    d.scenario_yaml = emitter.c_str();
  }
  throw_if_errors();
  return d;
}

Design loadDesign(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw DesignFileError(path + ": cannot open design file for reading");
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  try
  {
    return parseDesign(buffer.str());
  }
  catch (const DesignFileError& e)
  {
    throw DesignFileError(path + ": " + e.what());
  }
}

bool writeFileAtomically(const std::string& path, const std::string& content, std::string* error)
{
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  std::string tmpl = dir + "/." + base + ".tmpXXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  if (fd < 0)
  {
    *error = path + ": cannot create a temporary file in " + dir + ": " + std::strerror(errno);
    return false;
  }
  const std::string tmp_path(name.data());
  size_t written = 0;
  bool ok = true;
  while (written < content.size())
  {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0)
    {
      if (errno == EINTR)
      {
        continue;
      }
      *error = tmp_path + ": write failed: " + std::strerror(errno);
      ok = false;
      break;
    }
    written += static_cast<size_t>(n);
  }
  if (ok && ::fsync(fd) != 0)
  {
    *error = tmp_path + ": fsync failed: " + std::strerror(errno);
    ok = false;
  }
  // mkstemp creates the file 0600; a design or report is an ordinary, world-readable file.
  if (ok && ::fchmod(fd, 0644) != 0)
  {
    *error = tmp_path + ": chmod failed: " + std::strerror(errno);
    ok = false;
  }
  if (::close(fd) != 0 && ok)
  {
    *error = tmp_path + ": close failed: " + std::strerror(errno);
    ok = false;
  }
  if (ok && std::rename(tmp_path.c_str(), path.c_str()) != 0)
  {
    *error = path + ": rename from the temporary file failed: " + std::strerror(errno);
    ok = false;
  }
  if (!ok)
  {
    std::remove(tmp_path.c_str());
  }
  return ok;
}

}  // namespace observer_design
