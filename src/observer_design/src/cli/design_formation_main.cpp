// design_formation: offline design of the formation's global feedback and decentralised observers.
#include <observer_design/cli.h>

#include <malloc.h>

#include <iostream>

int main(int argc, char** argv)
{
  // A large design allocates and frees matrices of a few MB thousands of times (one robot problem after the
  // other). With glibc's defaults each of them is a fresh mmap and every page of it a page fault (about 0.1 s
  // of a 100-robot design); from the heap, kept between allocations, they are reused. Single process, short
  // lived: the memory kept is returned at exit.
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TOP_PAD, 64 * 1024 * 1024);
  std::ios::sync_with_stdio(false);
  return observer_design::runDesignFormation(std::vector<std::string>(argv + 1, argv + argc), std::cout, std::cerr);
}
