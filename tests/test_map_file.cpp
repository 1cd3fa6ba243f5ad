// Map files: lossless round trip; truncated, corrupt, wrong-version and bad-magic files fail
// with a message naming the problem and the byte offset; a failed save leaves no torn file.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "support/demo_scans.hpp"
#include "support/test_paths.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/kernels/depth_integration.hpp"

namespace vsep {
namespace {

using ::testing::HasSubstr;

constexpr std::size_t kHeaderSize = 128;
constexpr std::size_t kBlockBytes = 7764;

/// The demo room integrated from 3 scans, with some saliency labels and observation counts.
VoxelGrid sample_map() {
  const io::ScanDataset d = test::demo_scan_metadata();
  const std::vector<cv::Mat> depth = test::render_demo_scans(d);
  GridConfig c;
  c.resolution_m = d.resolution_m;
  c.bounds = d.bounds;
  VoxelGrid g(c);
  for (std::size_t i = 0; i < 3; ++i)
    (void)integrate_depth(g, depth[i], d.K, d.scans[i].T_W_C, IntegrationConfig{});
  int n = 0;
  for (uint32_t b = 0; b < g.num_blocks(); ++b)
    for (int i = 0; i < kBlockVoxels; i += 37, ++n) {
      const SaliencyState s =
          n % 3 == 0 ? SaliencyState::kSalient
                     : (n % 3 == 1 ? SaliencyState::kInhibited : SaliencyState::kNormal);
      g.set_saliency(b, i, static_cast<float>(n % 256), s, 0.25f * static_cast<float>(n));
      g.mutable_block(b).observations[static_cast<std::size_t>(i)] = static_cast<uint16_t>(n);
    }
  return g;
}

const std::vector<uint8_t>& sample_bytes() {
  static const std::vector<uint8_t> bytes = io::encode_map(sample_map());
  return bytes;
}

std::string decode_error(const std::vector<uint8_t>& bytes) {
  try {
    (void)io::decode_map(bytes, "m.vsepmap");
  } catch (const io::MapFileError& e) {
    return e.what();
  }
  return "(no error)";
}

std::vector<uint8_t> read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(MapFile, RoundTripIsLossless) {
  const VoxelGrid g = sample_map();
  const auto dir = test::temp_dir("map_round_trip");
  io::save_map(g, dir / "room.vsepmap");
  const VoxelGrid h = io::load_map(dir / "room.vsepmap");
  EXPECT_EQ(io::encode_map(h), io::encode_map(g));
  ASSERT_EQ(h.num_blocks(), g.num_blocks());
  g.for_each_block([&](const BlockKey& k, const VoxelBlock& a) {
    const VoxelBlock* b = h.find_block(k);
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(std::memcmp(a.log_odds.data(), b->log_odds.data(), sizeof a.log_odds), 0);
    EXPECT_EQ(a.known, b->known);
    EXPECT_EQ(a.saliency_state, b->saliency_state);
    EXPECT_EQ(a.observations, b->observations);
    EXPECT_EQ(a.occupied_count, b->occupied_count);
  });
  EXPECT_EQ(h.counts_in_bounds().free, g.counts_in_bounds().free);
  EXPECT_EQ(h.counts_in_bounds().occupied, g.counts_in_bounds().occupied);
  EXPECT_EQ(h.counts_in_bounds().salient, g.counts_in_bounds().salient);
  EXPECT_EQ(h.counts_in_bounds().inhibited, g.counts_in_bounds().inhibited);
  EXPECT_EQ(h.salient_voxels().size(), g.salient_voxels().size());
  EXPECT_DOUBLE_EQ(h.explored_fraction(), g.explored_fraction());
  EXPECT_EQ(std::filesystem::file_size(dir / "room.vsepmap"),
            kHeaderSize + g.num_blocks() * kBlockBytes);
  std::filesystem::remove_all(dir);
}

TEST(MapFile, EmptyMapRoundTrips) {
  GridConfig c;
  c.bounds = {Vec3d(-1, -2, 0), Vec3d(3, 2, 2.5)};
  c.resolution_m = 0.1;
  const VoxelGrid g(c);
  const auto bytes = io::encode_map(g);
  EXPECT_EQ(bytes.size(), kHeaderSize);
  const VoxelGrid h = io::decode_map(bytes, "empty");
  EXPECT_EQ(h.resolution(), 0.1);
  EXPECT_TRUE(h.bounds().min.isApprox(c.bounds.min));
  EXPECT_EQ(io::encode_map(h), bytes);
}

TEST(MapFile, EveryTruncationFailsNamingTheOffset) {
  const auto& full = sample_bytes();
  const std::vector<std::size_t> cuts = {0,
                                         3,
                                         8,
                                         15,
                                         16,
                                         100,
                                         kHeaderSize - 1,
                                         kHeaderSize,
                                         kHeaderSize + 1,
                                         kHeaderSize + kBlockBytes - 1,
                                         kHeaderSize + kBlockBytes + 500,
                                         full.size() - 1};
  for (const std::size_t n : cuts) {
    const std::vector<uint8_t> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    const std::string e = decode_error(cut);
    EXPECT_THAT(e, HasSubstr("m.vsepmap: byte offset ")) << n;
    EXPECT_THAT(e, HasSubstr("truncated")) << n << ": " << e;
  }
  // The offset names the first incomplete block.
  const std::vector<uint8_t> cut(full.begin(), full.begin() + kHeaderSize + 2 * kBlockBytes + 10);
  EXPECT_THAT(decode_error(cut),
              HasSubstr("byte offset " + std::to_string(kHeaderSize + 2 * kBlockBytes) + ":"));
  std::printf("[ example  ] %s\n", decode_error(cut).c_str());
}

TEST(MapFile, TrailingBytesFail) {
  auto bytes = sample_bytes();
  bytes.push_back(0);
  EXPECT_THAT(decode_error(bytes), HasSubstr("byte offset " + std::to_string(bytes.size() - 1) +
                                             ": 1 unexpected bytes"));
}

TEST(MapFile, BadMagicFails) {
  auto bytes = sample_bytes();
  bytes[2] = 'X';
  EXPECT_THAT(decode_error(bytes), HasSubstr("m.vsepmap: byte offset 0: bad magic"));
  const std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 0};
  EXPECT_THAT(decode_error(png), HasSubstr("bad magic"));
}

TEST(MapFile, WrongVersionFails) {
  auto bytes = sample_bytes();
  bytes[8] = 2;
  const std::string e = decode_error(bytes);
  EXPECT_THAT(e, HasSubstr("byte offset 8: unsupported format version 2"));
  std::printf("[ example  ] %s\n", e.c_str());
}

TEST(MapFile, CorruptHeaderFailsAtTheHeaderChecksum) {
  auto bytes = sample_bytes();
  bytes[40] ^= 0x10;  // a bound
  EXPECT_THAT(decode_error(bytes), HasSubstr("byte offset 120: header checksum mismatch"));
}

TEST(MapFile, CorruptBlockFailsNamingTheBlockAndItsOffset) {
  auto bytes = sample_bytes();
  const std::size_t block = 3, at = kHeaderSize + block * kBlockBytes + 1000;
  bytes[at] ^= 0x01;  // one bit of a log-odds value
  const std::string e = decode_error(bytes);
  const std::size_t start = kHeaderSize + block * kBlockBytes;
  EXPECT_THAT(e,
              HasSubstr("byte offset " + std::to_string(start) + ": block 3: checksum mismatch"));
  std::printf("[ example  ] %s\n", e.c_str());
}

TEST(MapFile, EveryByteFlipIsDetected) {
  // Flip each byte of the header and every 7th byte of the first block: all must fail.
  const auto& full = sample_bytes();
  for (std::size_t i = 0; i < kHeaderSize + kBlockBytes; i += i < kHeaderSize ? 1 : 7) {
    auto bytes = full;
    bytes[i] ^= 0xA5;
    EXPECT_THROW((void)io::decode_map(bytes, "m"), io::MapFileError) << "byte " << i;
  }
}

/// Rewrites the checksum of block j after editing it, to reach the semantic checks.
void reseal_block(std::vector<uint8_t>& bytes, std::size_t j) {
  const std::size_t start = kHeaderSize + j * kBlockBytes;
  const uint64_t sum =
      io::map_checksum(std::span<const uint8_t>(bytes).subspan(start, kBlockBytes - 8));
  std::memcpy(bytes.data() + start + kBlockBytes - 8, &sum, 8);
}

TEST(MapFile, InvalidContentWithAValidChecksumFailsNamingTheField) {
  auto bytes = sample_bytes();
  const std::size_t start = kHeaderSize + 1 * kBlockBytes;
  const std::size_t state_at = start + 76 + 512 * 8 + 5;  // saliency state of voxel 5
  bytes[state_at] = 9;
  reseal_block(bytes, 1);
  EXPECT_THAT(decode_error(bytes), HasSubstr("byte offset " + std::to_string(state_at) +
                                             ": block 1: invalid saliency state 9"));

  bytes = sample_bytes();
  std::memcpy(bytes.data() + kHeaderSize + 2 * kBlockBytes,
              bytes.data() + kHeaderSize + kBlockBytes, 12);  // repeat key
  reseal_block(bytes, 2);
  EXPECT_THAT(decode_error(bytes), HasSubstr("block 2: blocks are not sorted"));
}

TEST(MapFile, MissingFileNamesThePath) {
  try {
    (void)io::load_map("/nonexistent/dir/m.vsepmap");
    FAIL();
  } catch (const io::MapFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/dir/m.vsepmap"));
  }
  EXPECT_THROW(io::save_map(sample_map(), "/nonexistent/dir/m.vsepmap"), io::MapFileError);
}

// A save that fails half-way (here: the file size limit is hit, as a full disk would) must
// leave the previous file intact and no temporary behind.
TEST(MapFile, FailedSaveLeavesThePreviousFileIntactAndNoTemporary) {
  const auto dir = test::temp_dir("map_failed_save");
  const auto path = dir / "room.vsepmap";
  GridConfig c;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(2, 2, 2)};
  const VoxelGrid small(c);
  io::save_map(small, path);
  const auto old_bytes = read_file(path);

  struct rlimit saved {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  auto* old_handler = ::signal(SIGXFSZ, SIG_IGN);  // get EFBIG instead of the signal
  struct rlimit lim = saved;
  lim.rlim_cur = 20000;  // the sample map is ~20 blocks x 7.8 kB
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &lim), 0);
  std::string error;
  try {
    io::save_map(sample_map(), path);
  } catch (const io::MapFileError& e) {
    error = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::signal(SIGXFSZ, old_handler);

  EXPECT_THAT(error, HasSubstr("write failed after"));
  EXPECT_EQ(read_file(path), old_bytes) << "the previous map was damaged";
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "room.vsepmap") << "left behind: " << e.path();
  }
  EXPECT_EQ(entries, 1u);
  std::printf("[ example  ] %s\n", error.c_str());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vsep
