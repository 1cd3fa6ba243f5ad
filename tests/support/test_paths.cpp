#include "support/test_paths.hpp"

#include <unistd.h>

namespace vsep::test {

std::filesystem::path source_dir() { return VSEP_SOURCE_DIR; }

std::filesystem::path data_path(const std::filesystem::path& relative) { return source_dir() / "data" / relative; }

std::filesystem::path temp_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("vsep_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace vsep::test
