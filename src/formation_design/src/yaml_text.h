// Internal: small helpers for writing YAML text by hand.
#ifndef FORMATION_DESIGN_YAML_TEXT_H
#define FORMATION_DESIGN_YAML_TEXT_H

#include <string>

namespace formation_design
{
namespace internal
{
/// A string as a YAML scalar: plain when it is a safe identifier, double-quoted (escaped) otherwise.
std::string yamlScalar(const std::string& text);

/// Every line of `block` indented by `spaces`, ending with a newline.
std::string indentBlock(const std::string& block, int spaces);

}  // namespace internal
}  // namespace formation_design

#endif  // FORMATION_DESIGN_YAML_TEXT_H
