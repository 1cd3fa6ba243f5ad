// The child process of test_fault's kill test: loads two maps, says "ready" on stdout, then
// saves them alternately to OUT until it is killed, writing "s" after each completed save.
// Usage: fault_save_loop A.vsepmap B.vsepmap OUT.vsepmap

#include <cstdio>

#include "vsep/io/map_file.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s A.vsepmap B.vsepmap OUT.vsepmap\n", argv[0]);
    return 2;
  }
  const vsep::VoxelGrid a = vsep::io::load_map(argv[1]), b = vsep::io::load_map(argv[2]);
  std::printf("ready\n");
  std::fflush(stdout);
  for (;;) {
    vsep::io::save_map(a, argv[3]);
    std::printf("s\n");
    std::fflush(stdout);
    vsep::io::save_map(b, argv[3]);
    std::printf("s\n");
    std::fflush(stdout);
  }
}
