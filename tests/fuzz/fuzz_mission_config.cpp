// Fuzz target: a mission config document (io::parse_mission_config) and --set overrides
// (io::apply_overrides) over it; what is accepted must round-trip through io::to_yaml.
// Input: the document, then the --set values, one per line, after a line "---set".
// Contract (mission_config.hpp): bad text or a bad --set throws io::ConfigFileError; an
// accepted config written by to_yaml reads back to the same config (the same YAML again).

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "vsep/io/mission_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vsep;
  const std::string all(reinterpret_cast<const char*>(data), size);
  const std::string marker = "\n---set\n";
  const std::size_t cut = all.find(marker);
  const std::string doc = all.substr(0, cut);
  std::vector<std::string> sets;
  if (cut != std::string::npos) {
    std::istringstream lines(all.substr(cut + marker.size()));
    for (std::string line; std::getline(lines, line);)
      sets.push_back(line);
  }
  MissionConfig config;
  try {
    config = io::apply_overrides(io::parse_mission_config(doc, "fuzz.yaml"), sets);
  } catch (const io::ConfigFileError&) {
    return 0;
  }
  const std::string yaml = io::to_yaml(config);
  MissionConfig again;
  try {
    again = io::parse_mission_config(yaml, "to_yaml");
  } catch (const io::ConfigFileError& e) {
    vsep::fuzz::finding(std::string("to_yaml wrote a config that does not read back: ") + e.what() +
                        "\n" + yaml);
  }
  if (io::to_yaml(again) != yaml)
    vsep::fuzz::finding("to_yaml does not round-trip:\n" + yaml + "\n--- read back as\n" +
                        io::to_yaml(again));
  return 0;
}
