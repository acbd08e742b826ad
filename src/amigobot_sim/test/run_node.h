// Test helper: runs the simulator node (SIM_NODE_PATH, set by CMake) with extra command-line arguments, as a
// user would, and returns its exit status and everything it printed.
#ifndef AMIGOBOT_SIM_TEST_RUN_NODE_H
#define AMIGOBOT_SIM_TEST_RUN_NODE_H

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>
#include <utility>

inline std::pair<int, std::string> runNode(const std::string& args)
{
  const std::string command = std::string(SIM_NODE_PATH) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  std::array<char, 512> buffer{};
  while (pipe && fgets(buffer.data(), buffer.size(), pipe))
  {
    output += buffer.data();
  }
  const int status = pipe ? pclose(pipe) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

#endif  // AMIGOBOT_SIM_TEST_RUN_NODE_H
