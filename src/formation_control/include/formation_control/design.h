// The runtime's view of a formation design (docs/design_file.md): the types and the one reader are
// formation_design's; these are their names here, plus error-string forms of the reader for the ROS shells.
#ifndef FORMATION_CONTROL_DESIGN_H
#define FORMATION_CONTROL_DESIGN_H

#include <formation_design/design_file.h>

#include <string>
#include <vector>

namespace formation_control
{
using formation_design::checkRobotsMatch;
using formation_design::ControlMode;
using formation_design::Design;
using formation_design::Limits;
using formation_design::Matrix;
using formation_design::ObserverGains;
using formation_design::Pose2D;
using formation_design::ReadOptions;
using formation_design::ScenarioInfo;
using formation_design::ScheduleEntry;
using formation_design::Shape;
using formation_design::Vector;

/// Parses a design file's text (all of it, or as `options` say). On failure returns false and says what
/// and where (key path, expected and actual size); `design` is then unspecified.
bool parseDesign(const std::string& text, Design* design, std::string* error,
                 const ReadOptions& options = ReadOptions());

/// Reads a design file from disk, then parseDesign.
bool loadDesignFile(const std::string& path, Design* design, std::string* error,
                    const ReadOptions& options = ReadOptions());

}  // namespace formation_control

#endif  // FORMATION_CONTROL_DESIGN_H
