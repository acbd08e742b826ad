#include "formation_control/ros/parameter_reader.h"

#include "formation_control/parameter_rules.h"

#include <cmath>

namespace formation_control
{
std::optional<double> asNumber(const XmlRpc::XmlRpcValue& raw)
{
  if (raw.getType() == XmlRpc::XmlRpcValue::TypeDouble)
  {
    return static_cast<const double&>(raw);
  }
  if (raw.getType() == XmlRpc::XmlRpcValue::TypeInt)
  {
    return static_cast<const int&>(raw);
  }
  return std::nullopt;
}

std::string shownValue(const XmlRpc::XmlRpcValue& raw)
{
  switch (raw.getType())
  {
    case XmlRpc::XmlRpcValue::TypeString:
      return "the string '" + static_cast<const std::string&>(raw) + "'";
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<const bool&>(raw) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return "the integer " + std::to_string(static_cast<const int&>(raw));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      std::ostringstream out;
      out << "the number " << static_cast<const double&>(raw);
      return out.str();
    }
    case XmlRpc::XmlRpcValue::TypeArray:
      return "a list of " + std::to_string(raw.size()) + " entries";
    case XmlRpc::XmlRpcValue::TypeStruct:
      return "a dictionary";
    default:
      return "a value of another type";
  }
}

bool ParameterReader::raw(const std::string& name, XmlRpc::XmlRpcValue* value) const
{
  return pnh_.getParam(name, *value);
}

void ParameterReader::fail(const std::string& name, const std::string& rule)
{
  if (!rule.empty())
  {
    problems_ << "parameter " << pnh_.resolveName(name) << " " << rule << "\n";
  }
}

void ParameterReader::failEach(const std::string& lines)
{
  std::istringstream rules(lines);
  for (std::string line; std::getline(rules, line);)
  {
    problems_ << "parameter " << pnh_.getNamespace() << "/" << line << "\n";
  }
}

std::string ParameterReader::problems() const
{
  std::string problems = problems_.str();
  if (!problems.empty())
  {
    problems.pop_back();  // the last newline
  }
  return problems;
}

void ParameterReader::throwIfAnyProblem() const
{
  const std::string all = problems();
  if (!all.empty())
  {
    throw ConfigurationError(all);
  }
}

bool ParameterReader::getOfType(const std::string& name, XmlRpc::XmlRpcValue::Type type, const char* expected,
                                XmlRpc::XmlRpcValue* value)
{
  if (!raw(name, value))
  {
    return false;
  }
  if (value->getType() != type)
  {
    fail(name, std::string("must be ") + expected + ", got " + shownValue(*value));
    return false;
  }
  return true;
}

double ParameterReader::number(const std::string& name, double default_value)
{
  XmlRpc::XmlRpcValue value;
  if (!raw(name, &value))
  {
    return default_value;
  }
  const std::optional<double> read = asNumber(value);
  if (!read)
  {
    fail(name, "must be a number, got " + shownValue(value));
    return default_value;
  }
  if (!std::isfinite(*read))
  {
    fail(name, "must be finite");
    return default_value;
  }
  return *read;
}

double ParameterReader::positiveNumber(const std::string& name, double default_value)
{
  const double value = number(name, default_value);
  const std::string rule = positiveNumberRule(value);
  fail(name, rule);
  return rule.empty() ? value : default_value;
}

int ParameterReader::integer(const std::string& name, int default_value)
{
  XmlRpc::XmlRpcValue value;
  return getOfType(name, XmlRpc::XmlRpcValue::TypeInt, "an integer", &value) ? static_cast<int>(value) : default_value;
}

bool ParameterReader::boolean(const std::string& name, bool default_value)
{
  XmlRpc::XmlRpcValue value;
  return getOfType(name, XmlRpc::XmlRpcValue::TypeBoolean, "true or false", &value) ? static_cast<bool>(value) :
                                                                                      default_value;
}

std::string ParameterReader::text(const std::string& name, const std::string& default_value)
{
  XmlRpc::XmlRpcValue value;
  return getOfType(name, XmlRpc::XmlRpcValue::TypeString, "a string", &value) ? static_cast<std::string>(value) :
                                                                                default_value;
}

std::vector<std::string> ParameterReader::texts(const std::string& name, const std::vector<std::string>& default_value)
{
  XmlRpc::XmlRpcValue value;
  if (!raw(name, &value))
  {
    return default_value;
  }
  std::vector<std::string> read;
  for (int i = 0; value.getType() == XmlRpc::XmlRpcValue::TypeArray && i < value.size(); ++i)
  {
    if (value[i].getType() != XmlRpc::XmlRpcValue::TypeString)
    {
      break;
    }
    read.push_back(static_cast<std::string>(value[i]));
  }
  if (value.getType() != XmlRpc::XmlRpcValue::TypeArray || static_cast<int>(read.size()) != value.size())
  {
    fail(name, "must be a list of strings, got " + shownValue(value));
    return default_value;
  }
  return read;
}

std::string ParameterReader::choice(const std::string& name, const std::string& default_value,
                                    const std::vector<std::string>& allowed)
{
  const std::string value = text(name, default_value);
  const std::string rule = choiceRule(value, allowed);
  fail(name, rule);
  return rule.empty() ? value : default_value;
}

std::vector<double> ParameterReader::numbers(const std::string& name, const std::vector<double>& default_value,
                                             std::size_t size, const std::string& meaning)
{
  XmlRpc::XmlRpcValue value;
  if (!raw(name, &value))
  {
    return default_value;
  }
  const std::string rule = "must be a list of " + std::to_string(size) + " finite numbers " + meaning;
  if (value.getType() != XmlRpc::XmlRpcValue::TypeArray || static_cast<std::size_t>(value.size()) != size)
  {
    fail(name, rule + ", got " + shownValue(value));
    return default_value;
  }
  std::vector<double> values(size);
  for (int j = 0; j < value.size(); ++j)
  {
    const std::optional<double> read = asNumber(value[j]);
    if (!read || !std::isfinite(*read))
    {
      fail(name, rule + ", got " + shownValue(value));
      return default_value;
    }
    values[j] = *read;
  }
  return values;
}

std::vector<std::vector<double>> ParameterReader::numberRows(const std::string& name, std::size_t width,
                                                             const std::string& meaning)
{
  XmlRpc::XmlRpcValue value;
  if (!raw(name, &value))
  {
    return {};
  }
  const std::string rule =
      "must be a list of lists of " + std::to_string(width) + " finite numbers " + meaning + " (e.g. [] for none)";
  if (value.getType() != XmlRpc::XmlRpcValue::TypeArray)
  {
    fail(name, rule + ", got " + shownValue(value));
    return {};
  }
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < value.size(); ++i)
  {
    XmlRpc::XmlRpcValue& row = value[i];
    if (row.getType() != XmlRpc::XmlRpcValue::TypeArray || static_cast<std::size_t>(row.size()) != width)
    {
      fail(name, rule + ", got " + shownValue(value));
      return {};
    }
    std::vector<double> values(width);
    for (int j = 0; j < row.size(); ++j)
    {
      const std::optional<double> read = asNumber(row[j]);
      if (!read || !std::isfinite(*read))
      {
        fail(name, rule + ", got " + shownValue(value));
        return {};
      }
      values[j] = *read;
    }
    rows.push_back(values);
  }
  return rows;
}

}  // namespace formation_control
