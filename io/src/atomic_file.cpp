#include "vsep/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace vsep::io {
namespace {

/// Removes what writers of `path` left when they died mid-write (SIGKILL, a power cut): the
/// temporaries PATH.tmp.XXXXXX that no process holds. A writer holds an exclusive flock on
/// its temporary from creating it to renaming it, and the kernel drops the lock when the
/// writer dies, so a temporary whose lock can be taken has no writer, on any host or PID
/// namespace that shares the file system's locks. Younger than a second is left alone too
/// (the instant between a writer's mkstemp and its flock).
void remove_dead_temporaries(const std::filesystem::path& path) {
  const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
  const std::string prefix = path.filename().string() + ".tmp.";
  const auto now = std::filesystem::file_time_type::clock::now();
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() != prefix.size() + 6 || name.compare(0, prefix.size(), prefix) != 0) continue;
    std::error_code tec;
    const auto written = std::filesystem::last_write_time(it->path(), tec);
    if (tec || now - written < std::chrono::seconds(1)) continue;
    const int fd = ::open(it->path().c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {  // no writer holds it
      std::error_code ignored;
      std::filesystem::remove(it->path(), ignored);
    }
    ::close(fd);
  }
}

void fsync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // best effort: the rename itself has happened
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomic(const std::filesystem::path& path, std::span<const uint8_t> data) {
  // A unique temporary next to the target (same file system, so the rename is atomic),
  // locked while it is written; those of dead writers go first.
  remove_dead_temporaries(path);
  std::string tmpl = path.string() + ".tmp.XXXXXX";
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0)
    throw AtomicWriteError(path.string() +
                           ": cannot create a temporary file: " + std::strerror(errno));
  (void)::flock(fd, LOCK_EX);  // released by close(), or by the kernel if this process dies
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
  // Renamed while still open and locked, so that no cleaner can take it in between; then
  // closed (a close error after a successful fsync loses nothing the rename depends on).
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    ::close(fd);
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw AtomicWriteError(path.string() +
                           ": cannot rename the temporary file into place: " + ec.message());
  }
  ::close(fd);
  fsync_directory(path.parent_path());
}

std::string read_whole_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw FileReadError(path.string() + ": is a directory, not a file");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw FileReadError(path.string() + ": cannot open: " + std::strerror(errno));
  std::string out;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw FileReadError(path.string() + ": read error after " + std::to_string(out.size()) +
                          " bytes: " + std::strerror(err));
    }
    if (n == 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

void write_file_atomic(const std::filesystem::path& path, std::string_view text) {
  write_file_atomic(
      path, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

}  // namespace vsep::io
