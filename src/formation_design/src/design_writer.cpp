// Writes the design file by hand (no YAML emitter): the layout is fixed, so plain appends with an exact
// number formatter are an order of magnitude faster than yaml-cpp's emitter on a 50-robot design.
#include <formation_design/design_file.h>
#include <formation_design/number_format.h>

#include "yaml_text.h"

#include <cmath>

namespace formation_design
{
namespace
{
/// Sparse storage pays off only when it saves most of the numbers (a triplet costs three).
constexpr double SPARSE_FILL_LIMIT = 0.25;
/// Dense matrices up to this many entries go on one line; larger ones get a line per row.
constexpr Eigen::Index ONE_LINE_ENTRIES = 24;

bool isRowSelection(const Matrix& m, std::vector<int>* columns)
{
  columns->clear();
  if (m.rows() == 0 || m.cols() == 0)
  {
    return false;
  }
  for (Eigen::Index i = 0; i < m.rows(); ++i)
  {
    int column = -1;
    for (Eigen::Index j = 0; j < m.cols(); ++j)
    {
      const double v = m(i, j);
      if (v == 1.0 && column < 0)
      {
        column = static_cast<int>(j);
      }
      else if (v != 0.0)
      {
        return false;
      }
    }
    if (column < 0)
    {
      return false;
    }
    columns->push_back(column);
  }
  return true;
}

void appendInt(std::string* out, Eigen::Index value)
{
  out->append(std::to_string(value));
}

void appendRow(std::string* out, const Matrix& m, Eigen::Index i)
{
  out->push_back('[');
  for (Eigen::Index j = 0; j < m.cols(); ++j)
  {
    if (j > 0)
    {
      out->append(", ");
    }
    appendNumber(out, m(i, j));
  }
  out->push_back(']');
}

/// Appends " <value>\n" for a matrix that follows "key:"; block rows are indented by `indent` spaces.
void appendMatrix(std::string* out, const Matrix& m, int indent)
{
  if (m.rows() == 0)
  {
    out->append(" []\n");
    return;
  }
  std::vector<int> columns;
  if (isRowSelection(m, &columns))
  {
    out->append(" {rows: ");
    appendInt(out, m.rows());
    out->append(", cols: ");
    appendInt(out, m.cols());
    out->append(", select: [");
    for (size_t i = 0; i < columns.size(); ++i)
    {
      out->append(i > 0 ? ", " : "");
      appendInt(out, columns[i]);
    }
    out->append("]}\n");
    return;
  }
  const Eigen::Index nonzeros = (m.array() != 0.0).count();
  if (m.cols() > 0 && static_cast<double>(nonzeros) < SPARSE_FILL_LIMIT * static_cast<double>(m.size()))
  {
    out->append(" {rows: ");
    appendInt(out, m.rows());
    out->append(", cols: ");
    appendInt(out, m.cols());
    out->append(", entries: [");
    bool first = true;
    for (Eigen::Index i = 0; i < m.rows(); ++i)
    {
      for (Eigen::Index j = 0; j < m.cols(); ++j)
      {
        if (m(i, j) != 0.0)
        {
          out->append(first ? "[" : ", [");
          first = false;
          appendInt(out, i);
          out->append(", ");
          appendInt(out, j);
          out->append(", ");
          appendNumber(out, m(i, j));
          out->push_back(']');
        }
      }
    }
    out->append("]}\n");
    return;
  }
  if (m.size() <= ONE_LINE_ENTRIES)
  {
    out->append(" [");
    for (Eigen::Index i = 0; i < m.rows(); ++i)
    {
      out->append(i > 0 ? ", " : "");
      appendRow(out, m, i);
    }
    out->append("]\n");
    return;
  }
  out->push_back('\n');
  for (Eigen::Index i = 0; i < m.rows(); ++i)
  {
    out->append(static_cast<size_t>(indent), ' ');
    out->append("- ");
    appendRow(out, m, i);
    out->push_back('\n');
  }
}

void appendComplexList(std::string* out, const ComplexVector& values)
{
  out->push_back('[');
  for (Eigen::Index i = 0; i < values.size(); ++i)
  {
    out->append(i > 0 ? ", [" : "[");
    appendNumber(out, values(i).real());
    out->append(", ");
    appendNumber(out, values(i).imag());
    out->push_back(']');
  }
  out->push_back(']');
}

void appendNames(std::string* out, const std::vector<std::string>& names)
{
  out->push_back('[');
  for (size_t i = 0; i < names.size(); ++i)
  {
    out->append(i > 0 ? ", " : "");
    out->append(internal::yamlScalar(names[i]));
  }
  out->push_back(']');
}

void appendKeyNumber(std::string* out, const char* indent_and_key, double value)
{
  out->append(indent_and_key);
  out->append(": ");
  appendNumber(out, value);
  out->push_back('\n');
}

void appendHeader(std::string* out, const Design& d)
{
  out->append("# Formation design written by design_formation. Format: docs/design_file.md\n");
  out->append("format_version: ");
  appendInt(out, DESIGN_FORMAT_VERSION);
  out->append("\nname: ");
  out->append(internal::yamlScalar(d.name));
  out->append("\nrobots: ");
  appendNames(out, d.robots);
  out->push_back('\n');
  appendKeyNumber(out, "nominal_speed", d.nominal_speed);
  appendKeyNumber(out, "path_heading", d.path_heading);

  const PlatoonFunctions& pf = d.platoon_functions;
  out->append("platoon_functions:\n  kind: ");
  out->append(pf.generated ? "generated\n" : "explicit\n");
  if (pf.generated)
  {
    out->append("  tree: ");
    if (pf.tree == "edges")
    {
      out->push_back('[');
      for (size_t e = 0; e < pf.edges.size(); ++e)
      {
        out->append(e > 0 ? ", [" : "[");
        appendInt(out, pf.edges[e][0]);
        out->append(", ");
        appendInt(out, pf.edges[e][1]);
        out->push_back(']');
      }
      out->append("]\n");
    }
    else
    {
      out->append(internal::yamlScalar(pf.tree));
      out->push_back('\n');
    }
    appendKeyNumber(out, "  alpha", pf.alpha);
    appendKeyNumber(out, "  beta", pf.beta);
  }
  out->append("  H:");
  appendMatrix(out, pf.H, 4);

  out->append("shapes:\n");
  for (const Shape& shape : d.shapes)
  {
    out->append("  ");
    out->append(internal::yamlScalar(shape.name));
    out->append(": [");
    for (Eigen::Index i = 0; i < shape.offsets.rows(); ++i)
    {
      out->append(i > 0 ? ", " : "");
      appendRow(out, shape.offsets, i);
    }
    out->append("]\n");
  }
  out->append("limits: {max_linear_speed: ");
  appendNumber(out, d.limits.max_linear_speed);
  out->append(", max_angular_speed: ");
  appendNumber(out, d.limits.max_angular_speed);
  out->append(", max_linear_acceleration: ");
  appendNumber(out, d.limits.max_linear_acceleration);
  out->append(", max_angular_acceleration: ");
  appendNumber(out, d.limits.max_angular_acceleration);
  out->append("}\nstates: ");
  appendNames(out, d.states);
  out->push_back('\n');
  if (!d.track_modes.empty())
  {
    out->append("track_modes:\n");
    for (const ControlMode& mode : d.track_modes)
    {
      out->append("  - {shape: ");
      out->append(internal::yamlScalar(mode.shape));
      out->append(", curvature: ");
      appendNumber(out, mode.curvature);
      out->append("}\n");
    }
  }
  if (!d.scenario_yaml.empty())
  {
    out->append("scenario:\n");
    out->append(internal::indentBlock(d.scenario_yaml, 2));
  }
}

/// `mode: K` as a block's first line, where the reader's fast scan looks for it (mode 0: none).
void appendModeLine(std::string* out, int mode_index)
{
  if (mode_index > 0)
  {
    out->append("mode: ");
    appendInt(out, mode_index);
    out->push_back('\n');
  }
}

void appendModel(std::string* out, const ControlMode& d, int mode_index)
{
  out->append("---\n");
  appendModeLine(out, mode_index);
  out->append("model:\n  A:");
  appendMatrix(out, d.A, 4);
  out->append("  F:");
  appendMatrix(out, d.F, 4);
  const Verification& v = d.verification;
  out->append("verification:\n  exact: ");
  out->append(v.exact ? "true\n" : "false\n");
  appendKeyNumber(out, "  spectral_abscissa", v.spectral_abscissa);
  out->append("  closed_loop_eigenvalues: ");
  appendComplexList(out, v.closed_loop_eigenvalues);
  out->append("\n  controller_eigenvalues: ");
  appendComplexList(out, v.controller_eigenvalues);
  out->push_back('\n');
}

void appendRobot(std::string* out, const Design& design, const ControlMode& d, int mode_index, int i)
{
  out->append("---\n");
  appendModeLine(out, mode_index);
  out->append("robot: ");
  out->append(internal::yamlScalar(design.robots[i]));
  out->append("\nB:");
  appendMatrix(out, d.B[i], 2);
  out->append("C:");
  appendMatrix(out, d.C[i], 2);
  const ObserverGains& o = d.observers[i];
  out->append("observer:\n  order: ");
  appendInt(out, o.order);
  out->append("\n  method: ");
  out->append(internal::yamlScalar(o.method));
  out->append("\n  exact: ");
  out->append(o.exact ? "true\n" : "false\n");
  const std::pair<const char*, const Matrix*> gains[] = {
      {"  E:", &o.E}, {"  L:", &o.L}, {"  G:", &o.G}, {"  K:", &o.K}, {"  W:", &o.W}};
  for (const auto& gain : gains)
  {
    out->append(gain.first);
    appendMatrix(out, *gain.second, 4);
  }
  if (i < static_cast<int>(d.verification.per_robot.size()))
  {
    const RobotVerification& r = d.verification.per_robot[i];
    out->append("verification: {residual_20: ");
    appendNumber(out, r.residual_20);
    out->append(", residual_21: ");
    appendNumber(out, r.residual_21);
    out->append(", residual_22: ");
    appendNumber(out, r.residual_22);
    out->append(", observer_poles: ");
    appendComplexList(out, r.observer_poles);
    out->append("}\n");
  }
}

}  // namespace

std::string writeDesign(const Design& design)
{
  std::string out;
  out.reserve(4096);
  appendHeader(&out, design);
  for (int m = 0; m < design.modeCount(); ++m)
  {
    const ControlMode& mode = design.mode(m);
    appendModel(&out, mode, m);
    for (int i = 0; i < design.robotCount(); ++i)
    {
      appendRobot(&out, design, mode, m, i);
    }
  }
  return out;
}

}  // namespace formation_design
