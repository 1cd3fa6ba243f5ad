// Fuzz target: OctoMap files (io::read_octomap, what `vsep map FILE.bt|.ot` reads).
// Input: the first byte picks the extension (.bt or .ot), the rest is the file.
// Contract (octomap_io.hpp): a missing, unreadable, corrupt or non-OctoMap file throws
// io::OctomapError, nothing else escapes.

#include <cstdint>

#include "fuzz_support.hpp"
#include "vsep/io/octomap_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vsep;
  if (size == 0) return 0;
  const char* name = (data[0] & 1) ? "fuzz.ot" : "fuzz.bt";
  const std::filesystem::path p =
      vsep::fuzz::write_scratch(name, std::span<const uint8_t>(data + 1, size - 1));
  GridConfig config;
  config.resolution_m = 0.0;  // the tree's
  config.bounds = {{-2.0, -2.0, -1.0}, {2.0, 2.0, 1.0}};
  config.max_memory_bytes = std::size_t{256} << 20;
  try {
    const io::OctomapImport r = io::read_octomap(p, config);
    (void)r.grid.explored_fraction();
  } catch (const io::OctomapError&) {
  }
  return 0;
}
