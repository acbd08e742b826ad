// The formation types the spec (input) and the design (output) share: defined once, in formation_design
// (docs/design_file.md), and used here under observer_design's names.
#ifndef OBSERVER_DESIGN_FORMATION_TYPES_H
#define OBSERVER_DESIGN_FORMATION_TYPES_H

#include <formation_design/types.h>
#include <observer_design/numerics.h>

namespace observer_design
{
using formation_design::Limits;
using formation_design::PlatoonFunctions;
using formation_design::ScenarioInfo;
using formation_design::Shape;
}  // namespace observer_design

#endif  // OBSERVER_DESIGN_FORMATION_TYPES_H
