#include "vsep/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace vsep::io {
namespace {

/// This machine, as 8 hex digits (FNV-1a of the host name): temporaries are named after their
/// writer's host and process, so that only this host's dead writers' files are removed.
const std::string& host_tag() {
  static const std::string tag = [] {
    char name[256] = {};
    (void)::gethostname(name, sizeof name - 1);
    uint32_t h = 2166136261u;
    for (const char* c = name; *c != '\0'; ++c)
      h = (h ^ static_cast<unsigned char>(*c)) * 16777619u;
    char hex[9];
    std::snprintf(hex, sizeof hex, "%08x", h);
    return std::string(hex);
  }();
  return tag;
}

/// Removes what writers of `path` on this host left when they died mid-write (SIGKILL, a
/// power cut): NAME.tmp.HOST.PID.XXXXXX whose PID no longer runs. A live writer's temporary
/// (its PID runs) is left alone, and so is a reused PID's: at worst a stale file stays.
void remove_dead_temporaries(const std::filesystem::path& path) {
  const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
  const std::string prefix = path.filename().string() + ".tmp." + host_tag() + ".";
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    char* after = nullptr;
    const long pid = std::strtol(name.c_str() + prefix.size(), &after, 10);
    if (pid <= 0 || after == nullptr || *after != '.') continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours)
    std::error_code ignored;
    std::filesystem::remove(it->path(), ignored);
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
  // named after this host and process; those of dead writers go first.
  remove_dead_temporaries(path);
  std::string tmpl =
      path.string() + ".tmp." + host_tag() + "." + std::to_string(::getpid()) + ".XXXXXX";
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
