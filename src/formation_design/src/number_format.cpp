#include <formation_design/number_format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstring>

namespace formation_design
{
void appendNumber(std::string* out, double value)
{
  if (std::isnan(value))
  {
    out->append(".nan");
    return;
  }
  if (std::isinf(value))
  {
    out->append(value > 0 ? ".inf" : "-.inf");
    return;
  }
  if (value == 0.0)
  {
    out->append("0.0");  // also folds -0, whose sign no reader of a design needs
    return;
  }
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  const std::string_view text(buffer.data(), static_cast<size_t>(result.ptr - buffer.data()));
  const size_t exponent = text.find('e');
  const std::string_view mantissa = text.substr(0, exponent);
  out->append(mantissa);
  if (mantissa.find('.') == std::string_view::npos)
  {
    out->append(".0");
  }
  if (exponent != std::string_view::npos)
  {
    out->append(text.substr(exponent));
  }
}

std::string formatNumber(double value)
{
  std::string text;
  appendNumber(&text, value);
  return text;
}

bool isNonFiniteSpelling(std::string_view text)
{
  if (!text.empty() && (text[0] == '+' || text[0] == '-'))
  {
    text.remove_prefix(1);
  }
  static constexpr const char* SPELLINGS[] = {".nan", ".NaN", ".NAN", ".inf", ".Inf", ".INF"};
  for (const char* spelling : SPELLINGS)
  {
    if (text == spelling)
    {
      return true;
    }
  }
  return false;
}

std::optional<double> parseNumber(std::string_view text)
{
  if (!text.empty() && text[0] == '+')
  {
    text.remove_prefix(1);
  }
  if (text.empty() || text[0] == '+')
  {
    return std::nullopt;
  }
  double value = 0.0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size() || !std::isfinite(value))
  {
    return std::nullopt;
  }
  // from_chars also reads "inf" and "nan"; a YAML number has a digit.
  if (text.find_first_of("0123456789") == std::string_view::npos)
  {
    return std::nullopt;
  }
  return value;
}

}  // namespace formation_design
