#include "vsep/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace vsep::io {
namespace {

void fsync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // best effort: the rename itself has happened
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, std::span<const uint8_t> data) {
  // A unique temporary next to the target (same file system, so the rename is atomic).
  std::string tmpl = path.string() + ".tmp.XXXXXX";
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0)
    throw AtomicWriteError(path.string() +
                           ": cannot create a temporary file: " + std::strerror(errno));
  const std::filesystem::path tmp = tmpl;
  auto give_up = [&](const std::string& what, int err) {
    ::close(fd);
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw AtomicWriteError(path.string() + ": " + what + ": " + std::strerror(err) +
                           " (the previous file, if any, is intact)");
  };
  if (::fchmod(fd, 0644) != 0) give_up("cannot set permissions", errno);
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      give_up("write failed after " + std::to_string(done) + " of " + std::to_string(data.size()) +
                  " bytes",
              err);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) give_up("cannot flush", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw AtomicWriteError(path.string() + ": cannot close: " + std::strerror(err));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw AtomicWriteError(path.string() +
                           ": cannot rename the temporary file into place: " + ec.message());
  }
  fsync_directory(path.parent_path());
}

void write_file_atomic(const std::filesystem::path& path, std::string_view text) {
  write_file_atomic(
      path, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

}  // namespace vsep::io
