#pragma once
// Crash-safe file replacement: the data goes to a unique temporary file next to the target,
// is flushed to disk, and is renamed over the target, so readers see the old file or the
// new one, never a torn one. Used by every writer in vsep::io.

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string_view>

namespace vsep::io {

class AtomicWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws AtomicWriteError naming the file and the failing step (the previous file, if any,
/// is left intact and the temporary is removed).
void write_file_atomic(const std::filesystem::path& path, std::span<const uint8_t> data);
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

}  // namespace vsep::io
