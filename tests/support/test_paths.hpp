#pragma once

#include <filesystem>

namespace vsep::test {

/// Root of the source tree (for data/ files).
[[nodiscard]] std::filesystem::path source_dir();
/// data/<relative>
[[nodiscard]] std::filesystem::path data_path(const std::filesystem::path& relative);
/// A fresh empty directory under the system temp dir, unique to this process and name.
[[nodiscard]] std::filesystem::path temp_dir(const std::string& name);

}  // namespace vsep::test
