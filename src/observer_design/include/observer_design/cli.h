// The design_formation command line, as a library entry point (the executable only forwards to it).
#ifndef OBSERVER_DESIGN_CLI_H
#define OBSERVER_DESIGN_CLI_H

#include <ostream>
#include <string>
#include <vector>

namespace observer_design
{
/// The --help text, exit codes included.
std::string designFormationUsage();

/// Runs design_formation with `args` (without the program name). The design YAML (for `-o -`) or the check
/// report goes to `out`, messages and the report to `err`. Returns the exit code (see ExitCode in pipeline.h).
int runDesignFormation(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace observer_design

#endif  // OBSERVER_DESIGN_CLI_H
