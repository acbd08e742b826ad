#include "yaml_reader.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

namespace observer_design
{
namespace internal
{
std::string describeNode(const YAML::Node& node)
{
  if (!node.IsDefined() || node.IsNull())
  {
    return "null";
  }
  if (node.IsScalar())
  {
    return node.Scalar().empty() ? "''" : node.Scalar();
  }
  YAML::Emitter emitter;
  emitter << YAML::Flow << node;
  std::string text = emitter.c_str();
  constexpr size_t MAX_LENGTH = 80;
  if (text.size() > MAX_LENGTH)
  {
    text = text.substr(0, MAX_LENGTH - 3) + "...";
  }
  return text;
}

bool isNonFiniteScalar(const std::string& scalar)
{
  static const std::set<std::string> SPELLINGS = {".nan",  ".NaN",  ".NAN",  ".inf",  ".Inf",     ".INF",     "+.inf",
                                                  "+.Inf", "+.INF", "-.inf", "-.Inf", "-.INF",    "nan",      "NaN",
                                                  "inf",   "Inf",   "-inf",  "+inf",  "infinity", "-infinity"};
  return SPELLINGS.count(scalar) > 0;
}

std::string joinPath(const std::string& parent, const std::string& key)
{
  return parent.empty() ? key : parent + "." + key;
}

std::string indexPath(const std::string& parent, size_t index)
{
  return parent + "[" + std::to_string(index) + "]";
}

std::string seeDocument(const std::string& doc)
{
  return doc.empty() ? "" : " (see " + doc + ")";
}

void YamlReader::fail(const std::string& path, const YAML::Node& value, const std::string& rule)
{
  add(path + ": " + describeNode(value) + " is invalid: " + rule);
}

void YamlReader::failPlain(const std::string& path, const std::string& message)
{
  add(path + ": " + message);
}

void YamlReader::missing(const std::string& path, const std::string& what)
{
  add(path + ": missing required key (" + what + ")");
}

bool YamlReader::checkMap(const YAML::Node& node, const std::string& path, const std::vector<std::string>& allowed)
{
  if (!node.IsMap())
  {
    fail(path.empty() ? "spec" : path, node, "must be a map");
    return false;
  }
  bool ok = true;
  std::set<std::string> seen;
  for (const auto& entry : node)
  {
    if (!entry.first.IsScalar())
    {
      fail(path.empty() ? "spec" : path, entry.first, "keys must be plain strings");
      ok = false;
      continue;
    }
    const std::string key = entry.first.Scalar();
    if (!seen.insert(key).second)
    {
      failPlain(joinPath(path, key), "duplicate key");
      ok = false;
      continue;
    }
    bool known = false;
    for (const auto& name : allowed)
    {
      known = known || name == key;
    }
    if (!known)
    {
      std::string list;
      for (const auto& name : allowed)
      {
        list += (list.empty() ? "" : ", ") + name;
      }
      failPlain(joinPath(path, key), "unknown key (allowed here: " + list + ")");
      ok = false;
    }
  }
  return ok;
}

bool YamlReader::readString(const YAML::Node& node, const std::string& path, std::string* out)
{
  if (!node.IsScalar() || node.Scalar().empty())
  {
    fail(path, node, "must be a non-empty string");
    return false;
  }
  *out = node.Scalar();
  return true;
}

bool YamlReader::readNumber(const YAML::Node& node, const std::string& path, double* out)
{
  double value = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, value))
  {
    fail(path, node, "must be a number");
    return false;
  }
  if (!std::isfinite(value))
  {
    fail(path, node, "must be finite (NaN and Inf are not accepted anywhere)");
    return false;
  }
  *out = value;
  return true;
}

bool YamlReader::readInteger(const YAML::Node& node, const std::string& path, int* out)
{
  int value = 0;
  if (!node.IsScalar() || !YAML::convert<int>::decode(node, value))
  {
    fail(path, node, "must be an integer");
    return false;
  }
  *out = value;
  return true;
}

bool YamlReader::readNumberWith(const YAML::Node& node, const std::string& path, double* out,
                                const std::function<bool(double)>& rule_ok, const std::string& rule)
{
  double value = 0.0;
  if (!readNumber(node, path, &value))
  {
    return false;
  }
  if (!rule_ok(value))
  {
    fail(path, node, rule);
    return false;
  }
  *out = value;
  return true;
}

bool YamlReader::readMatrix(const YAML::Node& node, const std::string& path, int rows, int cols, Matrix* out)
{
  if (!node.IsSequence())
  {
    fail(path, node, "must be a matrix given as a list of rows");
    return false;
  }
  const int found_rows = static_cast<int>(node.size());
  if (found_rows == 0 && (rows == 0 || cols == 0 || rows < 0))
  {
    *out = Matrix(std::max(rows, 0), std::max(cols, 0));
    return true;
  }
  if (rows >= 0 && found_rows != rows)
  {
    fail(path, node, "must have " + std::to_string(rows) + " rows, has " + std::to_string(found_rows));
    return false;
  }
  int found_cols = -1;
  for (int i = 0; i < found_rows; ++i)
  {
    const YAML::Node row = node[i];
    if (!row.IsSequence())
    {
      fail(indexPath(path, i), row, "each row must be a list of numbers");
      return false;
    }
    if (found_cols < 0)
    {
      found_cols = static_cast<int>(row.size());
    }
    else if (static_cast<int>(row.size()) != found_cols)
    {
      fail(indexPath(path, i), row,
           "all rows must have the same length (row 0 has " + std::to_string(found_cols) + " entries)");
      return false;
    }
  }
  if (cols >= 0 && found_cols != cols)
  {
    fail(path, node, "must have " + std::to_string(cols) + " columns, has " + std::to_string(found_cols));
    return false;
  }
  Matrix m(found_rows, found_cols);
  bool ok = true;
  for (int i = 0; i < found_rows; ++i)
  {
    for (int j = 0; j < found_cols; ++j)
    {
      double value = 0.0;
      ok = readNumber(node[i][j], indexPath(indexPath(path, i), j), &value) && ok;
      m(i, j) = value;
    }
  }
  if (ok)
  {
    *out = m;
  }
  return ok;
}

bool YamlReader::readComplex(const YAML::Node& node, const std::string& path, std::complex<double>* out)
{
  if (node.IsScalar())
  {
    double re = 0.0;
    if (!readNumber(node, path, &re))
    {
      return false;
    }
    *out = {re, 0.0};
    return true;
  }
  if (!node.IsSequence() || node.size() != 2)
  {
    fail(path, node, "must be a real number or a pair [re, im]");
    return false;
  }
  double re = 0.0;
  double im = 0.0;
  const bool ok_re = readNumber(node[0], indexPath(path, 0), &re);
  const bool ok_im = readNumber(node[1], indexPath(path, 1), &im);
  if (!ok_re || !ok_im)
  {
    return false;
  }
  *out = {re, im};
  return true;
}

bool YamlReader::readComplexList(const YAML::Node& node, const std::string& path, int count,
                                 std::vector<std::complex<double>>* out)
{
  if (!node.IsSequence())
  {
    fail(path, node, "must be a list of numbers or [re, im] pairs");
    return false;
  }
  if (count >= 0 && static_cast<int>(node.size()) != count)
  {
    fail(path, node,
         "must have " + std::to_string(count) + " entries (the state dimension n), has " + std::to_string(node.size()));
    return false;
  }
  bool ok = true;
  std::vector<std::complex<double>> values(node.size());
  for (size_t i = 0; i < node.size(); ++i)
  {
    ok = readComplex(node[i], indexPath(path, i), &values[i]) && ok;
  }
  if (!ok)
  {
    return false;
  }
  // A real system's spectrum is closed under conjugation: every complex value needs its partner.
  std::vector<bool> used(values.size(), false);
  for (size_t i = 0; i < values.size(); ++i)
  {
    if (used[i] || values[i].imag() == 0.0)
    {
      continue;
    }
    bool found = false;
    for (size_t j = 0; j < values.size() && !found; ++j)
    {
      if (j != i && !used[j] && std::abs(values[j] - std::conj(values[i])) <= 1e-12 * (1.0 + std::abs(values[i])))
      {
        used[i] = used[j] = true;
        found = true;
      }
    }
    if (!found)
    {
      fail(indexPath(path, i), node[i], "complex values must come in conjugate pairs (no partner found)");
      ok = false;
    }
  }
  if (ok)
  {
    *out = values;
  }
  return ok;
}

bool YamlReader::checkAllFinite(const YAML::Node& node, const std::string& path)
{
  if (node.IsScalar())
  {
    if (isNonFiniteScalar(node.Scalar()))
    {
      fail(path, node, "must be finite (NaN and Inf are not accepted anywhere)");
      return false;
    }
    return true;
  }
  bool ok = true;
  if (node.IsSequence())
  {
    for (size_t i = 0; i < node.size(); ++i)
    {
      ok = checkAllFinite(node[i], indexPath(path, i)) && ok;
    }
  }
  else if (node.IsMap())
  {
    for (const auto& entry : node)
    {
      const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : describeNode(entry.first);
      ok = checkAllFinite(entry.second, joinPath(path, key)) && ok;
    }
  }
  return ok;
}

}  // namespace internal
}  // namespace observer_design
