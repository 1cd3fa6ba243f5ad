// Fault injection on the file layer (issue 25): a save killed with SIGKILL at random points,
// writes that fail (no space, a read-only file system, a path that is a directory), and reads
// of files replaced or truncated while they are read. The contract (atomic_file.hpp,
// map_file.hpp): a reader sees the old complete file or the new one, never a torn one; a
// failed write says what failed and leaves the previous file as it was, with no temporary
// left behind; a bad read is a MapFileError (OctomapError, ...), never a crash.
//
// The write failures are real ones, on a small tmpfs the test mounts (root, as CI runs):
// ENOSPC when it is full, EROFS once it is remounted read-only.

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "support/test_paths.hpp"
#include "vsep/io/atomic_file.hpp"
#include "vsep/io/map_export.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/io/mission_config.hpp"
#include "vsep/io/mission_report.hpp"
#include "vsep/io/octomap_io.hpp"
#include "vsep/io/scene_file.hpp"

extern char** environ;

namespace vsep {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::vector<uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// Two different maps of the same size class: the half-explored and the explored box room.
const VoxelGrid& map_a() {
  static const VoxelGrid g = io::load_map(test::data_path("maps/box_room_half.vsepmap"));
  return g;
}
const VoxelGrid& map_b() {
  static const VoxelGrid g = io::load_map(test::data_path("maps/box_room_explored.vsepmap"));
  return g;
}

std::size_t count_temporaries(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

TEST(Fault, ASaveKilledAtRandomPointsLeavesTheOldOrTheNewCompleteFile) {
  const fs::path dir = test::temp_dir("fault_kill");
  const fs::path a = dir / "a.vsepmap", b = dir / "b.vsepmap", out = dir / "out.vsepmap";
  io::save_map(map_a(), a);
  io::save_map(map_b(), b);
  const std::vector<uint8_t> bytes_a = read_bytes(a), bytes_b = read_bytes(b);
  ASSERT_NE(bytes_a, bytes_b);
  std::string helper = (fs::path(VSEP_TEST_TOOLS_DIR) / "fault_save_loop").string();
  std::mt19937 rng(25);
  std::uniform_int_distribution<int> delay_us(0, 8000);
  int saw_a = 0, saw_b = 0, saw_none = 0;
  constexpr int kKills = 300;
  for (int i = 0; i < kKills; ++i) {
    int pipe_fd[2];
    ASSERT_EQ(::pipe(pipe_fd), 0);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, pipe_fd[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, pipe_fd[0]);
    std::string s_a = a.string(), s_b = b.string(), s_out = out.string();
    char* argv[] = {helper.data(), s_a.data(), s_b.data(), s_out.data(), nullptr};
    pid_t pid = 0;
    ASSERT_EQ(::posix_spawn(&pid, helper.c_str(), &fa, nullptr, argv, environ), 0) << helper;
    posix_spawn_file_actions_destroy(&fa);
    ::close(pipe_fd[1]);
    char ready[6] = {};
    ASSERT_EQ(::read(pipe_fd[0], ready, 6), 6) << "the helper did not start";
    // After 0-2 completed saves (however long a save takes here), then anywhere in the next.
    for (int k = std::uniform_int_distribution<int>(0, 2)(rng); k > 0; --k) {
      char line[2] = {};
      ASSERT_EQ(::read(pipe_fd[0], line, 2), 2) << "the helper stopped saving";
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ::close(pipe_fd[0]);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the helper ended by itself (status " << status << ")";
    if (!fs::exists(out)) {
      ++saw_none;  // killed before its first save completed
      continue;
    }
    const std::vector<uint8_t> now = read_bytes(out);
    ASSERT_TRUE(now == bytes_a || now == bytes_b)
        << "kill " << i << ": a torn file of " << now.size() << " bytes";
    EXPECT_NO_THROW((void)io::load_map(out));
    ++(now == bytes_a ? saw_a : saw_b);
  }
  // Each killed save may leave its temporary; a later save of the same file removes those
  // no process holds (older than a second), so one more save after a second clears them.
  const std::size_t stale = count_temporaries(dir);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  io::save_map(map_a(), out);
  std::printf(
      "[ kills    ] %d: the old map %d times, the new %d, none yet %d; %zu temporaries "
      "of killed saves left after the last kill, %zu after one more save\n",
      kKills, saw_a, saw_b, saw_none, stale, count_temporaries(dir));
  EXPECT_LT(stale, static_cast<std::size_t>(kKills) / 4) << "killed saves' temporaries pile up";
  EXPECT_EQ(count_temporaries(dir), 0u);
  EXPECT_GT(saw_a, 0);
  EXPECT_GT(saw_b, 0);
  fs::remove_all(dir);
}

/// A tmpfs of `bytes` mounted on a fresh directory for the test's lifetime.
class SmallFileSystem {
 public:
  explicit SmallFileSystem(std::size_t bytes) : dir_(test::temp_dir("fault_tmpfs")) {
    const std::string opts = "size=" + std::to_string(bytes);
    mounted_ = ::mount("vsep_fault", dir_.c_str(), "tmpfs", 0, opts.c_str()) == 0;
    error_ = mounted_ ? "" : std::strerror(errno);
  }
  ~SmallFileSystem() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  SmallFileSystem(const SmallFileSystem&) = delete;
  SmallFileSystem& operator=(const SmallFileSystem&) = delete;
  [[nodiscard]] bool mounted() const { return mounted_; }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const fs::path& dir() const { return dir_; }
  bool remount_read_only() {
    return ::mount("vsep_fault", dir_.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }

 private:
  fs::path dir_;
  bool mounted_ = false;
  std::string error_;
};

#define REQUIRE_MOUNT(fs_)                                                             \
  do {                                                                                 \
    if (!(fs_).mounted()) {                                                            \
      if (::geteuid() != 0 || (fs_).error() == std::strerror(EPERM))                   \
        GTEST_SKIP() << "mounting a tmpfs needs root with CAP_SYS_ADMIN (CI has it): " \
                     << (fs_).error();                                                 \
      FAIL() << "cannot mount a tmpfs as root: " << (fs_).error();                     \
    }                                                                                  \
  } while (0)

/// Every writer of vsep::io that replaces a file, on `path` with `grid`.
struct Writer {
  const char* name;
  std::function<void(const VoxelGrid&, const fs::path&)> write;
};
std::vector<Writer> writers() {
  return {
      {"save_map", [](const VoxelGrid& g, const fs::path& p) { io::save_map(g, p); }},
      {"write_map_ply",
       [](const VoxelGrid& g, const fs::path& p) { (void)io::write_map_ply(g, p); }},
      {"write_octomap_bt",
       [](const VoxelGrid& g, const fs::path& p) { (void)io::write_octomap_bt(g, p); }},
      {"write_text_atomic",
       [](const VoxelGrid& g, const fs::path& p) {
         io::write_text_atomic(p, std::string(g.num_blocks() * 7000, 'x'));
       }},
  };
}

std::string what_failed(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Fault, NoSpaceLeftGivesAClearErrorAndLeavesThePreviousFileIntact) {
  SmallFileSystem small(std::size_t{4} << 20);
  REQUIRE_MOUNT(small);
  GridConfig c;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(1, 1, 1)};
  const VoxelGrid tiny(c);
  for (const Writer& w : writers()) {
    const fs::path p = small.dir() / (std::string(w.name) + ".out");
    w.write(tiny, p);
    const std::vector<uint8_t> before = read_bytes(p);
    // Fill the file system: no room for another byte.
    const fs::path filler = small.dir() / "filler";
    {
      std::FILE* f = std::fopen(filler.c_str(), "wb");
      ASSERT_NE(f, nullptr);
      const std::string chunk(4096, 'f');
      while (std::fwrite(chunk.data(), 1, chunk.size(), f) == chunk.size() && std::fflush(f) == 0) {
      }
      std::fclose(f);
      ASSERT_LT(fs::space(small.dir()).available, 4096u);
    }
    const std::string error = what_failed([&] { w.write(map_b(), p); });
    EXPECT_THAT(error, HasSubstr("No space left on device")) << w.name;
    EXPECT_THAT(error, HasSubstr(p.string())) << w.name << ": the error names the file";
    EXPECT_EQ(read_bytes(p), before) << w.name << ": the previous file changed";
    EXPECT_EQ(count_temporaries(small.dir()), 0u) << w.name << ": a temporary was left";
    std::printf("[ ENOSPC   ] %s: %s\n", w.name, error.c_str());
    fs::remove(p);
    fs::remove(filler);
  }
}

TEST(Fault, AReadOnlyFileSystemGivesAClearErrorAndLeavesThePreviousFileIntact) {
  SmallFileSystem small(std::size_t{8} << 20);
  REQUIRE_MOUNT(small);
  std::vector<std::pair<fs::path, std::vector<uint8_t>>> before;
  for (const Writer& w : writers()) {
    const fs::path p = small.dir() / (std::string(w.name) + ".out");
    w.write(map_a(), p);
    before.emplace_back(p, read_bytes(p));
  }
  ASSERT_TRUE(small.remount_read_only()) << std::strerror(errno);
  const std::vector<Writer> ws = writers();
  for (std::size_t i = 0; i < before.size(); ++i) {
    const Writer& w = ws[i];
    const std::string error = what_failed([&] { w.write(map_b(), before[i].first); });
    EXPECT_THAT(error, HasSubstr("Read-only file system")) << w.name;
    EXPECT_EQ(read_bytes(before[i].first), before[i].second) << w.name;
    EXPECT_NO_THROW((void)io::load_map(before[0].first));
    std::printf("[ EROFS    ] %s: %s\n", w.name, error.c_str());
  }
}

TEST(Fault, APathThatIsADirectoryIsAClearErrorAndTheDirectoryStays) {
  const fs::path dir = test::temp_dir("fault_isdir");
  const fs::path target = dir / "map.vsepmap";
  fs::create_directories(target / "inside");
  for (const Writer& w : writers()) {
    const std::string error = what_failed([&] { w.write(map_a(), target); });
    EXPECT_THAT(error, HasSubstr(target.string())) << w.name;
    EXPECT_NE(error, "(no error)") << w.name;
    EXPECT_TRUE(fs::is_directory(target / "inside")) << w.name;
    EXPECT_EQ(count_temporaries(dir), 0u) << w.name;
    std::printf("[ EISDIR   ] %s: %s\n", w.name, error.c_str());
  }
  // And every reader given a directory says so, naming it.
  const std::vector<std::pair<const char*, std::function<void()>>> readers = {
      {"load_map", [&] { (void)io::load_map(target); }},
      {"read_octomap", [&] { (void)io::read_octomap(target, map_a().config()); }},
      {"read_json", [&] { (void)io::read_json(target); }},
      {"load_scene", [&] { (void)io::load_scene(target); }},
      {"load_mission_config", [&] { (void)io::load_mission_config(target); }},
  };
  for (const auto& [name, read] : readers) {
    const std::string error = what_failed(read);
    EXPECT_THAT(error, HasSubstr(target.string())) << name;
    std::printf("[ EISDIR   ] %s: %s\n", name, error.c_str());
  }
  fs::remove_all(dir);
}

TEST(Fault, ReadsOfAFileReplacedWhileTheyReadSeeTheOldOrTheNewMap) {
  const fs::path dir = test::temp_dir("fault_replace");
  const fs::path p = dir / "m.vsepmap";
  io::save_map(map_a(), p);
  const std::vector<uint8_t> bytes_a = io::encode_map(map_a()), bytes_b = io::encode_map(map_b());
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (int i = 0; !stop.load(); ++i)
      io::save_map(i % 2 ? map_a() : map_b(), p);
  });
  int ok = 0, failed = 0;
  for (int i = 0; i < 200; ++i) {
    try {
      const std::vector<uint8_t> got = io::encode_map(io::load_map(p));
      ok += (got == bytes_a || got == bytes_b) ? 1 : 0;
    } catch (const io::MapFileError& e) {
      ++failed;
      ADD_FAILURE() << "a read during replacement failed: " << e.what();
    }
  }
  stop = true;
  writer.join();
  EXPECT_EQ(ok, 200);
  EXPECT_EQ(failed, 0);
  fs::remove_all(dir);
}

TEST(Fault, ReadsOfFilesTruncatedInPlaceFailCleanly) {
  const fs::path dir = test::temp_dir("fault_truncate");
  const fs::path map = dir / "m.vsepmap", bt = dir / "m.bt", ot = dir / "m.ot";
  io::save_map(map_a(), map);
  (void)io::write_octomap_bt(map_a(), bt);
  (void)io::write_octomap_ot(map_a(), ot);
  std::mt19937 rng(7);
  for (const fs::path& p : {map, bt, ot}) {
    const std::vector<uint8_t> full = read_bytes(p);
    for (int i = 0; i < 40; ++i) {
      const auto len =
          static_cast<off_t>(std::uniform_int_distribution<std::size_t>(0, full.size() - 1)(rng));
      {
        std::ofstream(p, std::ios::binary)
            .write(reinterpret_cast<const char*>(full.data()),
                   static_cast<std::streamsize>(full.size()));
      }
      ASSERT_EQ(::truncate(p.c_str(), len), 0);  // in place, not through a rename
      const std::string error = what_failed([&] {
        if (p == map)
          (void)io::load_map(p);
        else
          (void)io::read_octomap(p, map_a().config());
      });
      EXPECT_NE(error, "(no error)") << p << " cut to " << len;
      EXPECT_THAT(error, HasSubstr(p.string())) << p << " cut to " << len;
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vsep
