// design_formation: offline design of the formation's global feedback and decentralised observers.
#include <observer_design/cli.h>

#include <iostream>

int main(int argc, char** argv)
{
  std::ios::sync_with_stdio(false);
  return observer_design::runDesignFormation(std::vector<std::string>(argv + 1, argv + argc), std::cout, std::cerr);
}
