// The design file (docs/design_file.md) is read and written by the formation_design library, which the
// runtime and the simulator share; the tool uses it under observer_design's names.
//
// Writing:  writeFileAtomically(path, writeDesign(design), &error);   // temp file + rename, or nothing
// Reading:  Design design = loadDesign(path);                         // throws DesignFileError with the key path
#ifndef OBSERVER_DESIGN_DESIGN_FILE_H
#define OBSERVER_DESIGN_DESIGN_FILE_H

#include <formation_design/design_file.h>
#include <observer_design/formation_types.h>

namespace observer_design
{
using formation_design::Design;
using formation_design::DesignFileError;
using formation_design::loadDesign;
using formation_design::parseDesign;
using formation_design::RobotVerification;
using formation_design::Verification;
using formation_design::writeDesign;
using formation_design::writeFileAtomically;
/// One robot's observer as the runtime applies it: z' = E z + L B_i u + G y, u = K z + W y.
using ObserverDesign = formation_design::ObserverGains;
}  // namespace observer_design

#endif  // OBSERVER_DESIGN_DESIGN_FILE_H
