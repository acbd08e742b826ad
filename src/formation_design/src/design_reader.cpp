// Reads the design file (docs/design_file.md). The file is a header document, a model document and one
// document per robot, so a robot's controller parses the header and its own block only: the documents are
// split on their `---` lines and identified by their first key before any YAML is parsed.
#include <formation_design/design_file.h>
#include <formation_design/number_format.h>
#include <formation_design/track.h>

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

namespace formation_design
{
namespace
{
/// Thrown inside the reader; the entry points turn it into a DesignFileError that names the file kind and
/// the document that describes it.
struct ContentError
{
  std::string message;
};

[[noreturn]] void fail(const std::string& path, const std::string& what)
{
  throw ContentError{(path.empty() ? std::string() : "'" + path + "': ") + what};
}

/// Runs `read`, turning its ContentError into "<kind>: <message> (<doc>)".
template <typename Read>
auto reported(const char* kind, const char* doc, Read read) -> decltype(read())
{
  try
  {
    return read();
  }
  catch (const ContentError& e)
  {
    throw DesignFileError(std::string(kind) + ": " + e.message + " (" + doc + ")");
  }
}

std::string join(const std::string& parent, const std::string& key)
{
  return parent.empty() ? key : parent + "." + key;
}

std::string at(const std::string& parent, size_t index)
{
  return parent + "[" + std::to_string(index) + "]";
}

YAML::Node required(const YAML::Node& map, const std::string& path, const std::string& key)
{
  if (!map.IsMap())
  {
    fail(path, "expected a map");
  }
  YAML::Node node = map[key];
  if (!node.IsDefined() || node.IsNull())
  {
    fail(join(path, key), "missing");
  }
  return node;
}

double number(const YAML::Node& node, const std::string& path)
{
  if (!node.IsScalar())
  {
    fail(path, "expected a number");
  }
  const std::string& text = node.Scalar();
  const std::optional<double> value = parseNumber(text);
  if (!value)
  {
    fail(path, isNonFiniteSpelling(text) ? "must be finite, got " + text : "expected a number, got '" + text + "'");
  }
  return *value;
}

double positive(const YAML::Node& node, const std::string& path)
{
  const double value = number(node, path);
  if (!(value > 0.0))
  {
    fail(path, "must be > 0, got " + node.Scalar());
  }
  return value;
}

int integer(const YAML::Node& node, const std::string& path)
{
  const double value = number(node, path);
  if (value != std::floor(value) || std::fabs(value) > 1e9)
  {
    fail(path, "expected an integer, got " + node.Scalar());
  }
  return static_cast<int>(value);
}

std::string scalarText(const YAML::Node& node, const std::string& path)
{
  if (!node.IsScalar())
  {
    fail(path, "expected a string");
  }
  return node.Scalar();
}

bool boolean(const YAML::Node& node, const std::string& path)
{
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value))
  {
    fail(path, "expected true or false");
  }
  return value;
}

void checkSize(const std::string& path, const char* what, Eigen::Index expected, Eigen::Index actual)
{
  if (expected >= 0 && expected != actual)
  {
    fail(path, "expected " + std::to_string(expected) + " " + what + ", got " + std::to_string(actual));
  }
}

Eigen::Index index(const YAML::Node& node, const std::string& path, Eigen::Index bound)
{
  const int value = integer(node, path);
  if (value < 0 || value >= bound)
  {
    fail(path, "index " + std::to_string(value) + " out of range [0, " + std::to_string(bound) + ")");
  }
  return value;
}

/// A matrix in any of the file's three forms: a list of rows, a row selection {rows, cols, select} or sparse
/// triplets {rows, cols, entries}. rows/cols < 0 mean "any" (a list of zero rows then has zero columns).
Matrix matrix(const YAML::Node& node, const std::string& path, Eigen::Index rows, Eigen::Index cols)
{
  if (node.IsMap())
  {
    const Eigen::Index r = integer(required(node, path, "rows"), join(path, "rows"));
    const Eigen::Index c = integer(required(node, path, "cols"), join(path, "cols"));
    checkSize(path, "rows", rows, r);
    checkSize(path, "columns", cols, c);
    if (r < 0 || c < 0)
    {
      fail(path, "rows and cols must be >= 0");
    }
    Matrix m = Matrix::Zero(r, c);
    if (const YAML::Node select = node["select"])
    {
      if (!select.IsSequence())
      {
        fail(join(path, "select"), "expected a list of column indices");
      }
      checkSize(join(path, "select"), "indices (one per row)", r, static_cast<Eigen::Index>(select.size()));
      for (size_t i = 0; i < select.size(); ++i)
      {
        m(static_cast<Eigen::Index>(i), index(select[i], at(join(path, "select"), i), c)) = 1.0;
      }
    }
    else if (const YAML::Node entries = node["entries"])
    {
      if (!entries.IsSequence())
      {
        fail(join(path, "entries"), "expected a list of [row, column, value]");
      }
      for (size_t e = 0; e < entries.size(); ++e)
      {
        const std::string entry_path = at(join(path, "entries"), e);
        const YAML::Node entry = entries[e];
        if (!entry.IsSequence() || entry.size() != 3)
        {
          fail(entry_path, "expected [row, column, value]");
        }
        m(index(entry[0], at(entry_path, 0), r), index(entry[1], at(entry_path, 1), c)) =
            number(entry[2], at(entry_path, 2));
      }
    }
    else
    {
      fail(path, "a matrix map needs `select` or `entries`");
    }
    return m;
  }
  if (!node.IsSequence())
  {
    fail(path, "expected a matrix (a list of rows, or {rows, cols, select | entries})");
  }
  const Eigen::Index r = static_cast<Eigen::Index>(node.size());
  // `[]` stands for any matrix with zero rows, or with zero columns when the rows are known.
  if (r == 0 && (rows <= 0 || cols == 0))
  {
    return Matrix::Zero(std::max<Eigen::Index>(rows, 0), std::max<Eigen::Index>(cols, 0));
  }
  checkSize(path, "rows", rows, r);
  const Eigen::Index c = node[0].IsSequence() ? static_cast<Eigen::Index>(node[0].size()) : -1;
  checkSize(path, "columns", cols, c);
  Matrix m(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
  {
    const std::string row_path = at(path, static_cast<size_t>(i));
    const YAML::Node row = node[static_cast<size_t>(i)];
    if (!row.IsSequence() || static_cast<Eigen::Index>(row.size()) != c)
    {
      fail(row_path, "expected a row of " + std::to_string(c) + " numbers");
    }
    for (Eigen::Index j = 0; j < c; ++j)
    {
      m(i, j) = number(row[static_cast<size_t>(j)], at(row_path, static_cast<size_t>(j)));
    }
  }
  return m;
}

ComplexVector complexList(const YAML::Node& node, const std::string& path)
{
  if (!node.IsSequence())
  {
    fail(path, "expected a list of [re, im]");
  }
  ComplexVector values(static_cast<Eigen::Index>(node.size()));
  for (size_t i = 0; i < node.size(); ++i)
  {
    const YAML::Node pair = node[i];
    if (!pair.IsSequence() || pair.size() != 2)
    {
      fail(at(path, i), "expected [re, im]");
    }
    values(static_cast<Eigen::Index>(i)) = {number(pair[0], at(at(path, i), 0)), number(pair[1], at(at(path, i), 1))};
  }
  return values;
}

std::vector<std::string> names(const YAML::Node& node, const std::string& path)
{
  if (!node.IsSequence() || node.size() == 0)
  {
    fail(path, "expected a non-empty list of names");
  }
  std::vector<std::string> out;
  std::set<std::string> unique;
  for (size_t i = 0; i < node.size(); ++i)
  {
    out.push_back(scalarText(node[i], at(path, i)));
    if (out.back().empty() || !unique.insert(out.back()).second)
    {
      fail(at(path, i), out.back().empty() ? "empty name" : "duplicate name '" + out.back() + "'");
    }
  }
  return out;
}

YAML::Node load(const std::string& text, const std::string& what)
{
  try
  {
    return YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    throw ContentError{"malformed YAML in the " + what + " at line " + std::to_string(e.mark.line + 1) + ", column " +
                       std::to_string(e.mark.column + 1) + ": " + e.msg};
  }
}

Limits readLimits(const YAML::Node& node, const Limits& defaults, bool all_required)
{
  Limits limits = defaults;
  if (!node.IsDefined() || node.IsNull())
  {
    if (all_required)
    {
      fail("limits", "missing");
    }
    return limits;
  }
  if (!node.IsMap())
  {
    fail("limits", "expected a map");
  }
  const std::pair<const char*, double*> fields[] = {
      {"max_linear_speed", &limits.max_linear_speed},
      {"max_angular_speed", &limits.max_angular_speed},
      {"max_linear_acceleration", &limits.max_linear_acceleration},
      {"max_angular_acceleration", &limits.max_angular_acceleration},
  };
  for (const auto& entry : node)
  {
    const std::string key = entry.first.Scalar();
    bool known = false;
    for (const auto& field : fields)
    {
      if (key == field.first)
      {
        *field.second = positive(entry.second, join("limits", key));
        known = true;
      }
    }
    if (!known)
    {
      fail(join("limits", key),
           "unknown key (expected max_linear_speed, max_angular_speed, max_linear_acceleration, "
           "max_angular_acceleration)");
    }
  }
  if (all_required)
  {
    for (const auto& field : fields)
    {
      required(node, "limits", field.first);
    }
  }
  return limits;
}

/// `scenario.track`: {waypoints: [[x, y], ...], corner_radius: R, closed: bool}, resolved here so that a bad
/// geometry is refused at read time.
TrackSpec readTrack(const YAML::Node& node)
{
  const std::string path = "scenario.track";
  if (!node.IsMap())
  {
    fail(path, "expected a map {waypoints: [[x, y], ...], corner_radius: R, closed: true|false}");
  }
  for (const auto& entry : node)
  {
    const std::string key = entry.first.Scalar();
    if (key != "waypoints" && key != "corner_radius" && key != "closed")
    {
      fail(join(path, key), "unknown key (expected waypoints, corner_radius, closed)");
    }
  }
  TrackSpec spec;
  const std::string waypoints_path = join(path, "waypoints");
  const YAML::Node waypoints = required(node, path, "waypoints");
  if (!waypoints.IsSequence())
  {
    fail(waypoints_path, "expected a list of [x, y]");
  }
  for (size_t i = 0; i < waypoints.size(); ++i)
  {
    const std::string point_path = at(waypoints_path, i);
    const YAML::Node point = waypoints[i];
    if (!point.IsSequence() || point.size() != 2)
    {
      fail(point_path, "expected [x, y]");
    }
    spec.waypoints.push_back({number(point[0], at(point_path, 0)), number(point[1], at(point_path, 1))});
  }
  if (node["corner_radius"])
  {
    spec.corner_radius = number(node["corner_radius"], join(path, "corner_radius"));
    if (spec.corner_radius < 0.0)
    {
      fail(join(path, "corner_radius"), "must be >= 0, got " + node["corner_radius"].Scalar());
    }
  }
  if (node["closed"])
  {
    spec.closed = boolean(node["closed"], join(path, "closed"));
  }
  try
  {
    Track::build(spec);
  }
  catch (const TrackError& e)
  {
    fail(path, e.what());
  }
  return spec;
}

ScenarioInfo readScenario(const YAML::Node& node, int robot_count)
{
  ScenarioInfo scenario;
  if (!node.IsDefined() || node.IsNull())
  {
    return scenario;
  }
  if (!node.IsMap())
  {
    fail("scenario", "expected a map");
  }
  if (const YAML::Node poses = node["initial_poses"])
  {
    const Matrix m = matrix(poses, "scenario.initial_poses", robot_count, 3);
    for (Eigen::Index i = 0; i < m.rows(); ++i)
    {
      scenario.initial_poses.push_back(Pose2D{m(i, 0), m(i, 1), m(i, 2)});
    }
  }
  if (const YAML::Node schedule = node["schedule"])
  {
    if (!schedule.IsSequence())
    {
      fail("scenario.schedule", "expected a list of {t, shape, heading}");
    }
    double previous_time = -std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < schedule.size(); ++i)
    {
      const std::string path = at("scenario.schedule", i);
      ScheduleEntry entry;
      entry.time = number(required(schedule[i], path, "t"), join(path, "t"));
      if (entry.time < previous_time)
      {
        fail(join(path, "t"), "schedule times must not decrease");
      }
      previous_time = entry.time;
      if (schedule[i]["shape"])
      {
        entry.shape = scalarText(schedule[i]["shape"], join(path, "shape"));
      }
      if (schedule[i]["heading"])
      {
        entry.heading = number(schedule[i]["heading"], join(path, "heading"));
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
    scenario.duration = number(node["duration"], "scenario.duration");
  }
  if (node["settle_time"])
  {
    scenario.settle_time = number(node["settle_time"], "scenario.settle_time");
  }
  if (node["track"])
  {
    scenario.track = readTrack(node["track"]);
    for (size_t i = 0; i < scenario.schedule.size(); ++i)
    {
      if (scenario.schedule[i].heading)
      {
        fail(join(at("scenario.schedule", i), "heading"),
             "a heading event has no meaning on a track (the track gives the heading); remove `heading` or the track");
      }
    }
  }
  if (node["world"])
  {
    scenario.world = scalarText(node["world"], "scenario.world");
    if (scenario.world.empty())
    {
      fail("scenario.world",
           "expected a world name (amigobot_sim/config/worlds/<name>.yaml) or a path; "
           "leave the key out for an empty world");
    }
  }
  return scenario;
}

std::string emitYaml(const YAML::Node& node)
{
  YAML::Emitter emitter;
  emitter << node;
  return emitter.c_str();
}

/// One `---` document of the file and what its first key says it is.
struct Document
{
  enum class Kind
  {
    HEADER,
    MODEL,
    ROBOT,
    UNKNOWN
  };
  Kind kind = Kind::UNKNOWN;
  std::string robot;       ///< Kind::ROBOT only
  int mode = 0;            ///< MODEL, ROBOT: the control mode (`mode: K` as the first line; absent: 0)
  bool mode_known = true;  ///< false: the fast scan could not read K (the parsed YAML says)
  std::string_view text;
};

/// The next line after `start` that is neither blank nor a comment ("" at the end); advances start.
std::string_view nextContentLine(std::string_view text, size_t* start)
{
  while (*start < text.size())
  {
    size_t end = text.find('\n', *start);
    if (end == std::string_view::npos)
    {
      end = text.size();
    }
    std::string_view line = text.substr(*start, end - *start);
    *start = end + 1;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first != std::string_view::npos && line[first] != '#')
    {
      return line;
    }
  }
  return {};
}

/// The value of `key: value` on a line, trimmed; nullopt for a quoted value or a comment (left to the YAML parser).
std::optional<std::string> plainValue(std::string_view line, size_t key_length)
{
  std::string_view value = line.substr(key_length);
  const size_t b = value.find_first_not_of(' ');
  const size_t e = value.find_last_not_of(" \r");
  value = b == std::string_view::npos ? std::string_view() : value.substr(b, e - b + 1);
  if (value.empty() || value[0] == '"' || value[0] == '\'' || value.find('#') != std::string_view::npos)
  {
    return std::nullopt;
  }
  return std::string(value);
}

/// What a document is, from its first line that is neither blank nor a comment: `format_version:` (the header),
/// `model:` or `robot: NAME`; a block of mode K > 0 starts with `mode: K` and has its kind on the next line.
void identify(Document* doc)
{
  size_t start = 0;
  std::string_view line = nextContentLine(doc->text, &start);
  if (line.substr(0, 5) == "mode:")
  {
    const auto value = plainValue(line, 5);
    int mode = -1;
    doc->mode_known = false;
    if (value)
    {
      const auto result = std::from_chars(value->data(), value->data() + value->size(), mode);
      doc->mode_known = result.ec == std::errc() && result.ptr == value->data() + value->size();
    }
    doc->mode = doc->mode_known ? mode : 0;
    line = nextContentLine(doc->text, &start);
  }
  if (line.substr(0, 6) == "model:")
  {
    doc->kind = Document::Kind::MODEL;
  }
  else if (line.substr(0, 6) == "robot:")
  {
    if (const auto name = plainValue(line, 6))
    {
      doc->kind = Document::Kind::ROBOT;
      doc->robot = *name;
    }
  }
  else if (line.substr(0, 15) == "format_version:")
  {
    doc->kind = Document::Kind::HEADER;
  }
}

/// Splits on lines that start with `---` (YAML's document marker; anything after it on the line belongs to
/// the document). Empty documents are dropped.
std::vector<Document> splitDocuments(const std::string& text)
{
  std::vector<Document> docs;
  size_t doc_start = 0;
  size_t line_start = 0;
  const auto flush = [&](size_t end) {
    Document doc;
    doc.text = std::string_view(text).substr(doc_start, end - doc_start);
    if (doc.text.find_first_not_of(" \t\r\n") != std::string_view::npos)
    {
      docs.push_back(doc);
    }
  };
  while (line_start < text.size())
  {
    size_t line_end = text.find('\n', line_start);
    if (line_end == std::string::npos)
    {
      line_end = text.size();
    }
    if (text.compare(line_start, 3, "---") == 0 &&
        (line_start + 3 == line_end || text[line_start + 3] == ' ' || text[line_start + 3] == '\r'))
    {
      flush(line_start);
      doc_start = line_start + 3;
    }
    line_start = line_end + 1;
  }
  flush(text.size());
  for (Document& doc : docs)
  {
    identify(&doc);
  }
  return docs;
}

void readHeader(const YAML::Node& root, Design* d)
{
  if (!root.IsMap())
  {
    fail("", "the first document must be a map (the header)");
  }
  d->format_version = integer(required(root, "", "format_version"), "format_version");
  if (d->format_version != DESIGN_FORMAT_VERSION)
  {
    fail("format_version", "this reader understands format_version " + std::to_string(DESIGN_FORMAT_VERSION) +
                               ", the file has " + std::to_string(d->format_version) +
                               ": design the spec again with design_formation");
  }
  d->name = scalarText(required(root, "", "name"), "name");
  d->robots = names(required(root, "", "robots"), "robots");
  const int robot_count = d->robotCount();
  d->nominal_speed = positive(required(root, "", "nominal_speed"), "nominal_speed");
  d->path_heading = number(required(root, "", "path_heading"), "path_heading");

  const YAML::Node pf = required(root, "", "platoon_functions");
  PlatoonFunctions& f = d->platoon_functions;
  const std::string kind = scalarText(required(pf, "platoon_functions", "kind"), "platoon_functions.kind");
  if (kind != "generated" && kind != "explicit")
  {
    fail("platoon_functions.kind", "must be generated or explicit, got '" + kind + "'");
  }
  f.generated = kind == "generated";
  if (f.generated)
  {
    const YAML::Node tree = required(pf, "platoon_functions", "tree");
    if (tree.IsSequence())
    {
      f.tree = "edges";
      for (size_t e = 0; e < tree.size(); ++e)
      {
        const std::string path = at("platoon_functions.tree", e);
        if (!tree[e].IsSequence() || tree[e].size() != 2)
        {
          fail(path, "expected an edge [i, j]");
        }
        f.edges.push_back({static_cast<int>(index(tree[e][0], at(path, 0), robot_count)),
                           static_cast<int>(index(tree[e][1], at(path, 1), robot_count))});
      }
    }
    else
    {
      f.tree = scalarText(tree, "platoon_functions.tree");
    }
    f.alpha = number(required(pf, "platoon_functions", "alpha"), "platoon_functions.alpha");
    f.beta = number(required(pf, "platoon_functions", "beta"), "platoon_functions.beta");
  }
  f.H = matrix(required(pf, "platoon_functions", "H"), "platoon_functions.H", -1,
               3 * static_cast<Eigen::Index>(robot_count));
  if (f.H.rows() == 0)
  {
    fail("platoon_functions.H", "needs at least one function");
  }

  const YAML::Node shapes = required(root, "", "shapes");
  if (!shapes.IsMap() || shapes.size() == 0)
  {
    fail("shapes", "expected a non-empty map name -> offsets");
  }
  for (const auto& entry : shapes)
  {
    Shape shape;
    shape.name = entry.first.Scalar();
    shape.offsets = matrix(entry.second, join("shapes", shape.name), robot_count, 2);
    d->shapes.push_back(shape);
  }
  d->limits = readLimits(root["limits"], Limits(), true);
  if (root["states"])
  {
    d->states = names(root["states"], "states");
    checkSize("states", "names (n = N + k)", d->stateCount(), static_cast<Eigen::Index>(d->states.size()));
  }
  if (const YAML::Node modes = root["track_modes"])
  {
    if (!modes.IsSequence())
    {
      fail("track_modes", "expected a list of {shape, curvature}");
    }
    for (size_t m = 0; m < modes.size(); ++m)
    {
      const std::string path = at("track_modes", m);
      ControlMode mode;
      mode.shape = scalarText(required(modes[m], path, "shape"), join(path, "shape"));
      if (!d->hasShape(mode.shape))
      {
        fail(join(path, "shape"), "unknown shape '" + mode.shape + "'");
      }
      mode.curvature = number(required(modes[m], path, "curvature"), join(path, "curvature"));
      if (mode.curvature == 0.0)
      {
        fail(join(path, "curvature"), "must not be 0 (mode 0 is the straight path)");
      }
      d->track_modes.push_back(mode);
    }
  }
  if (root["scenario"])
  {
    d->scenario = readScenario(root["scenario"], robot_count);
    d->scenario_yaml = emitYaml(root["scenario"]);
    for (size_t i = 0; i < d->scenario.schedule.size(); ++i)
    {
      const auto& shape = d->scenario.schedule[i].shape;
      if (shape && !d->hasShape(*shape))
      {
        fail(join(at("scenario.schedule", i), "shape"), "unknown shape '" + *shape + "'");
      }
    }
  }
}

/// Key paths of mode m > 0 start with "mode[m]." ("mode[1].model.A", "mode[1].robot2.observer.L").
std::string modePath(int mode, const std::string& path)
{
  return mode == 0 ? path : "mode[" + std::to_string(mode) + "]." + path;
}

void readModel(const YAML::Node& root, const Design& d, int mode_index, ControlMode* mode)
{
  const int n = d.stateCount();
  const auto path = [mode_index](const std::string& p) { return modePath(mode_index, p); };
  const YAML::Node model = required(root, path(""), "model");
  mode->A = matrix(required(model, path("model"), "A"), path("model.A"), n, n);
  mode->F =
      matrix(required(model, path("model"), "F"), path("model.F"), 2 * static_cast<Eigen::Index>(d.robotCount()), n);
  const std::string vpath = path("verification");
  const YAML::Node v = required(root, path(""), "verification");
  mode->verification.exact = boolean(required(v, vpath, "exact"), join(vpath, "exact"));
  mode->verification.spectral_abscissa =
      number(required(v, vpath, "spectral_abscissa"), join(vpath, "spectral_abscissa"));
  mode->verification.closed_loop_eigenvalues =
      complexList(required(v, vpath, "closed_loop_eigenvalues"), join(vpath, "closed_loop_eigenvalues"));
  if (v["controller_eigenvalues"])
  {
    mode->verification.controller_eigenvalues =
        complexList(v["controller_eigenvalues"], join(vpath, "controller_eigenvalues"));
  }
  mode->model_loaded = true;
}

void readRobot(const YAML::Node& root, int i, const Design& design, int mode_index, ControlMode* d)
{
  const std::string& robot = design.robots[static_cast<size_t>(i)];
  const int n = design.stateCount();
  const int r = design.measurementCount();
  const int k = design.functionCount();
  const int robot_count = design.robotCount();
  // Key paths start with the robot's name: "robot2.observer.L" (mode m > 0: "mode[m].robot2.observer.L").
  const std::string base = modePath(mode_index, robot);
  d->B[i] = matrix(required(root, "", "B"), join(base, "B"), n, 2);
  Matrix c = matrix(required(root, "", "C"), join(base, "C"), r, n);
  // The runtime builds y_i = [theta_bar_i; h] directly, so C_i must be exactly that selector.
  Matrix expected = Matrix::Zero(r, n);
  expected(0, i) = 1.0;
  expected.block(1, robot_count, k, k).setIdentity();
  if ((c - expected).cwiseAbs().maxCoeff() != 0.0)
  {
    fail(join(base, "C"),
         "must select (theta_bar_" + std::to_string(i + 1) + ", h_1..h_" + std::to_string(k) + ") from S");
  }
  d->C[i] = c;

  const std::string path = join(base, "observer");
  const YAML::Node o = required(root, "", "observer");
  ObserverGains& g = d->observers[i];
  g.order = integer(required(o, path, "order"), join(path, "order"));
  if (g.order < 0)
  {
    fail(join(path, "order"), "must be >= 0");
  }
  g.method = scalarText(required(o, path, "method"), join(path, "method"));
  g.exact = boolean(required(o, path, "exact"), join(path, "exact"));
  const int p = g.order;
  g.E = matrix(required(o, path, "E"), join(path, "E"), p, p);
  g.L = matrix(required(o, path, "L"), join(path, "L"), p, n);
  g.G = matrix(required(o, path, "G"), join(path, "G"), p, r);
  g.K = matrix(required(o, path, "K"), join(path, "K"), 2, p);
  g.W = matrix(required(o, path, "W"), join(path, "W"), 2, r);
  if (p > 0 && g.E.eigenvalues().real().maxCoeff() >= 0.0)
  {
    fail(join(path, "E"), "is not Hurwitz");
  }
  if (const YAML::Node v = root["verification"])
  {
    const std::string vpath = join(base, "verification");
    RobotVerification& rv = d->verification.per_robot[i];
    rv.residual_20 = number(required(v, vpath, "residual_20"), join(vpath, "residual_20"));
    rv.residual_21 = number(required(v, vpath, "residual_21"), join(vpath, "residual_21"));
    rv.residual_22 = number(required(v, vpath, "residual_22"), join(vpath, "residual_22"));
    if (v["observer_poles"])
    {
      rv.observer_poles = complexList(v["observer_poles"], join(vpath, "observer_poles"));
    }
  }
  d->robot_block_loaded[i] = true;
}

}  // namespace

namespace
{
Design readDesign(const std::string& text, const ReadOptions& options)
{
  const std::vector<Document> docs = splitDocuments(text);
  if (docs.empty())
  {
    fail("", "the file is empty");
  }
  Design d;
  readHeader(load(std::string(docs[0].text), "header"), &d);
  const int robot_count = d.robotCount();
  int wanted = -1;
  if (options.robot)
  {
    wanted = d.robotIndex(*options.robot);
    if (wanted < 0)
    {
      std::string list;
      for (const auto& name : d.robots)
      {
        list += (list.empty() ? "" : ", ") + name;
      }
      fail("robots", "robot '" + *options.robot + "' is not in the design '" + d.name + "' (robots: " + list + ")");
    }
  }
  const int mode_count = d.modeCount();
  const auto mode_at = [&d](int m) -> ControlMode& { return m == 0 ? d : d.track_modes[static_cast<size_t>(m - 1)]; };
  for (int m = 0; m < mode_count; ++m)
  {
    ControlMode& mode = mode_at(m);
    mode.B.assign(robot_count, Matrix());
    mode.C.assign(robot_count, Matrix());
    mode.observers.assign(robot_count, ObserverGains());
    mode.verification.per_robot.assign(robot_count, RobotVerification());
    mode.robot_block_loaded.assign(robot_count, false);
  }

  std::vector<std::vector<bool>> seen(mode_count, std::vector<bool>(robot_count, false));
  std::vector<bool> model_seen(mode_count, false);
  for (size_t doc_index = 1; doc_index < docs.size(); ++doc_index)
  {
    Document doc = docs[doc_index];
    const std::string where = "document " + std::to_string(doc_index + 1);
    YAML::Node parsed;
    bool is_parsed = false;
    const auto parse = [&](const std::string& what) {
      if (!is_parsed)
      {
        parsed = load(std::string(doc.text), where + what);
        is_parsed = true;
      }
      return parsed;
    };
    if ((doc.kind != Document::Kind::MODEL && doc.kind != Document::Kind::ROBOT) || !doc.mode_known)
    {
      // The fast scan could not tell (a comment or a quoted value first): the document's keys say.
      const YAML::Node keys = parse("");
      if (keys.IsMap() && keys["model"])
      {
        doc.kind = Document::Kind::MODEL;
      }
      else if (keys.IsMap() && keys["robot"])
      {
        doc.kind = Document::Kind::ROBOT;
        doc.robot = scalarText(keys["robot"], "robot");
      }
      else
      {
        fail("", where + " is neither the model nor a robot block");
      }
      doc.mode = keys["mode"] ? integer(keys["mode"], where + ".mode") : 0;
    }
    if (doc.mode < 0 || doc.mode >= mode_count)
    {
      fail("mode", where + " is for mode " + std::to_string(doc.mode) + ", but the header lists " +
                       std::to_string(mode_count) + " (mode 0 and " + std::to_string(mode_count - 1) + " track_modes)");
    }
    if (doc.kind == Document::Kind::MODEL)
    {
      if (model_seen[doc.mode])
      {
        fail(modePath(doc.mode, "model"), "two model blocks");
      }
      model_seen[doc.mode] = true;
      if (options.read_model)
      {
        readModel(parse(" (model)"), d, doc.mode, &mode_at(doc.mode));
      }
      continue;
    }
    const int robot = d.robotIndex(doc.robot);
    if (robot < 0)
    {
      fail("robot", where + " is for robot '" + doc.robot + "', which is not in `robots`");
    }
    if (seen[doc.mode][robot])
    {
      fail(modePath(doc.mode, "robot"), "two blocks for robot '" + d.robots[robot] + "'");
    }
    seen[doc.mode][robot] = true;
    if (!options.read_robots || (wanted >= 0 && robot != wanted))
    {
      continue;
    }
    readRobot(parse(" (robot " + d.robots[robot] + ")"), robot, d, doc.mode, &mode_at(doc.mode));
  }
  for (int m = 0; m < mode_count; ++m)
  {
    if (options.read_model && !model_seen[m])
    {
      fail(modePath(m, "model"), "missing (the document with A and F)");
    }
    for (int i = 0; i < robot_count; ++i)
    {
      if (!seen[m][i] && (wanted < 0 || wanted == i))
      {
        fail(modePath(m, d.robots[i]), "missing: no block for this robot");
      }
    }
  }
  return d;
}

FormationBasics readBasics(const std::string& text, const Limits& defaults)
{
  const std::vector<Document> docs = splitDocuments(text);
  if (docs.empty())
  {
    fail("", "the file is empty");
  }
  const YAML::Node root = load(std::string(docs[0].text), "first document");
  if (!root.IsMap())
  {
    fail("", "expected a map with `robots` (a formation spec or a design)");
  }
  FormationBasics basics;
  if (root["name"])
  {
    basics.name = scalarText(root["name"], "name");
  }
  basics.robots = names(required(root, "", "robots"), "robots");
  basics.limits = readLimits(root["limits"], defaults, false);
  if (root["scenario"])
  {
    basics.scenario = readScenario(root["scenario"], static_cast<int>(basics.robots.size()));
    basics.scenario_yaml = emitYaml(root["scenario"]);
  }
  return basics;
}
}  // namespace

Design parseDesign(const std::string& text, const ReadOptions& options)
{
  return reported("design file", "docs/design_file.md", [&] { return readDesign(text, options); });
}

namespace
{
/// Reads the file at `path` and parses it with `parse`; every error starts with the path.
template <typename Parse>
auto parseFile(const std::string& path, Parse parse) -> decltype(parse(std::string()))
{
  const std::string content = readTextFile(path);
  try
  {
    return parse(content);
  }
  catch (const DesignFileError& e)
  {
    throw DesignFileError(path + ": " + e.what());
  }
}
}  // namespace

Design loadDesign(const std::string& path, const ReadOptions& options)
{
  return parseFile(path, [&](const std::string& text) { return parseDesign(text, options); });
}

FormationBasics parseFormationBasics(const std::string& text, const Limits& defaults)
{
  return reported("formation spec", "docs/spec_format.md", [&] { return readBasics(text, defaults); });
}

FormationBasics loadFormationBasics(const std::string& path, const Limits& defaults)
{
  return parseFile(path, [&](const std::string& text) { return parseFormationBasics(text, defaults); });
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

}  // namespace formation_design
