#include "yaml_text.h"

#include <algorithm>
#include <cctype>
#include <cstdio>

namespace formation_design
{
namespace internal
{
namespace
{
bool isReservedWord(const std::string& text)
{
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  static const char* const WORDS[] = {"true", "false", "yes", "no", "on", "off", "y", "n", "null", "nan", "inf"};
  return std::any_of(std::begin(WORDS), std::end(WORDS), [&lower](const char* w) { return lower == w; });
}
}  // namespace

std::string yamlScalar(const std::string& text)
{
  const bool plain =
      !text.empty() && (std::isalpha(static_cast<unsigned char>(text[0])) || text[0] == '_') &&
      std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isalnum(c) || c == '_' || c == '-'; }) &&
      !isReservedWord(text);
  if (plain)
  {
    return text;
  }
  std::string quoted = "\"";
  for (unsigned char c : text)
  {
    if (c == '"' || c == '\\')
    {
      quoted.push_back('\\');
      quoted.push_back(static_cast<char>(c));
    }
    else if (c < 0x20)
    {
      char escape[8];
      std::snprintf(escape, sizeof(escape), "\\x%02x", c);
      quoted.append(escape);
    }
    else
    {
      quoted.push_back(static_cast<char>(c));
    }
  }
  quoted.push_back('"');
  return quoted;
}

std::string indentBlock(const std::string& block, int spaces)
{
  std::string out;
  size_t start = 0;
  while (start < block.size())
  {
    size_t end = block.find('\n', start);
    if (end == std::string::npos)
    {
      end = block.size();
    }
    out.append(static_cast<size_t>(spaces), ' ');
    out.append(block, start, end - start);
    out.push_back('\n');
    start = end + 1;
  }
  return out;
}

}  // namespace internal
}  // namespace formation_design
