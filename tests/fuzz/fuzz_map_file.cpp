// Fuzz target: a .vsepmap file (io::decode_map, what io::load_map reads).
// Contract (map_file.hpp): a bad file throws io::MapFileError; a map it accepts encodes and
// decodes again to the same bytes.

#include <cstdint>
#include <span>

#include "fuzz_support.hpp"
#include "vsep/io/map_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vsep;
  std::optional<VoxelGrid> grid;
  try {
    grid.emplace(io::decode_map(std::span<const uint8_t>(data, size), "fuzz.vsepmap"));
  } catch (const io::MapFileError&) {
    return 0;
  }
  const std::vector<uint8_t> bytes = io::encode_map(*grid);
  const VoxelGrid again = io::decode_map(bytes, "encode_map");
  if (io::encode_map(again) != bytes) vsep::fuzz::finding("encode_map does not round-trip");
  (void)grid->explored_fraction();
  return 0;
}
