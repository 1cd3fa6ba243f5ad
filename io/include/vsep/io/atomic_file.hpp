#pragma once
// Crash-safe file replacement: the data goes to a unique temporary file next to the target,
// is flushed to disk, and is renamed over the target, so readers see the old file or the
// new one, never a torn one. Used by every writer in vsep::io.
//
// The temporary is PATH.tmp.XXXXXX, flock'ed by its writer until the rename. A writer killed
// mid-write leaves it behind; the next write of PATH removes every such temporary older than
// a second whose lock it can take (no process holds it: tests/test_fault.cpp kills saves at
// random points to check both). Readers never look at temporaries.

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace vsep::io {

class AtomicWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The whole of a file, for the readers of vsep::io: throws FileReadError naming the path
/// when it is missing, a directory, or cannot be read (libstdc++'s streams throw, fail or read
/// nothing there, depending on the call; this says which).
class FileReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
[[nodiscard]] std::string read_whole_file(const std::filesystem::path& path);
/// read_whole_file for a loader with its own error type: a FileReadError is rethrown as
/// Error(message + suffix).
template <class Error>
[[nodiscard]] std::string read_whole_file_as(const std::filesystem::path& path,
                                             const std::string& suffix = {}) {
  try {
    return read_whole_file(path);
  } catch (const FileReadError& e) {
    throw Error(e.what() + suffix);
  }
}

/// Throws AtomicWriteError naming the file and the failing step (the previous file, if any,
/// is left intact and the temporary is removed).
void write_file_atomic(const std::filesystem::path& path, std::span<const uint8_t> data);
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

}  // namespace vsep::io
