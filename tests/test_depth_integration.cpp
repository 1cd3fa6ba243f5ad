// Depth integration: analytic cases, bad input, determinism across thread counts, the
// incremental counters against a full recount, and the memory cap.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cstdio>
#include <map>

#include "support/demo_scans.hpp"
#include "support/reference_integration.hpp"
#include "support/room_scene.hpp"
#include "vsep/io/map_file.hpp"
#include "vsep/kernels/depth_integration.hpp"

namespace vsep {
namespace {

// The integrated scan explores at least this fraction of the bounds (a floor, not a target).
constexpr double kMinExploredFraction = 0.3;

constexpr double kR = 0.25;  // exact in binary: positions below sit exactly on faces

GridConfig box_config(double r = kR) {
  GridConfig c;
  c.resolution_m = r;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(4, 4, 2)};
  c.margin_m = 0.5;
  return c;
}

IntegrationConfig range(double max_range_m) {
  IntegrationConfig c;
  c.max_range_m = max_range_m;
  return c;
}

/// Every known voxel with its log-odds.
std::map<VoxelKey, float> known_voxels(const VoxelGrid& g) {
  std::map<VoxelKey, float> out;
  g.for_each_block([&](const BlockKey& b, const VoxelBlock& block) {
    for (int i = 0; i < kBlockVoxels; ++i)
      if (block.is_known(i)) out[voxel_of(b, i)] = block.log_odds[static_cast<std::size_t>(i)];
  });
  return out;
}

IntegrationResult integrate_one(VoxelGrid& g, const Vec3d& origin, const Vec3d& end,
                                double max_range = 5.0) {
  const std::vector<Vec3d> pts{end};
  return integrate_points(g, pts, origin, range(max_range));
}

// Voxel centres at r = 0.25: (k + 0.5) * 0.25.
Vec3d centre(int x, int y, int z) {
  return Vec3d((x + 0.5) * kR, (y + 0.5) * kR, (z + 0.5) * kR);
}

TEST(Integration, OneRayMarksFreeAlongAndTheEndpointHit) {
  VoxelGrid g(box_config());
  const IntegrationResult res = integrate_one(g, centre(1, 4, 4), centre(8, 4, 4));
  ASSERT_TRUE(res.ok()) << res.message;
  EXPECT_EQ(res.rays, 1u);
  EXPECT_EQ(res.voxels_miss, 7u);
  EXPECT_EQ(res.voxels_hit, 1u);
  const auto known = known_voxels(g);
  ASSERT_EQ(known.size(), 8u);
  for (int x = 1; x <= 7; ++x)
    EXPECT_EQ(known.at(VoxelKey{x, 4, 4}), g.log_odds_miss()) << x;
  EXPECT_EQ(known.at(VoxelKey{8, 4, 4}), g.log_odds_hit());
  // One hit (p = 0.65) is below the occupancy threshold 0.7; a second scan makes it occupied.
  EXPECT_EQ(g.state(VoxelKey{8, 4, 4}), VoxelState::kFree);
  (void)integrate_one(g, centre(1, 4, 4), centre(8, 4, 4));
  EXPECT_EQ(g.state(VoxelKey{8, 4, 4}), VoxelState::kOccupiedNormal);
  EXPECT_EQ(g.counts_in_bounds().occupied, 1u);
  EXPECT_EQ(g.counts_in_bounds().free, 7u);
}

TEST(Integration, WallAtAKnownDistance) {
  // A fronto-parallel wall at x = 3.1 m seen from x = 0.5 m: constant z-depth 2.6 m. At
  // r = 0.2 every endpoint lies in voxel column x = 15 ([3.0, 3.2)), everything between free.
  GridConfig c = box_config(0.2);
  VoxelGrid g(c);
  const PinholeIntrinsics K{40.0, 40.0, 15.5, 11.5, 32, 24};
  Pose T_W_C = Pose::Identity();
  T_W_C.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical z = world x, optical x = -world y
  T_W_C.translation() = Vec3d(0.5, 2.0, 1.0);
  const cv::Mat depth(K.height, K.width, CV_32FC1, cv::Scalar(2.6));
  for (int scan = 0; scan < 2; ++scan) {
    const IntegrationResult res = integrate_depth(g, depth, K, T_W_C, range(5.0));
    ASSERT_TRUE(res.ok()) << res.message;
    EXPECT_EQ(res.rays, 32u * 24u);
  }
  std::size_t occupied = 0, free = 0;
  for (const auto& [k, lo] : known_voxels(g)) {
    const bool occ = is_occupied(g.state(k));
    if (occ) {
      ++occupied;
      EXPECT_EQ(k.x, 15) << "occupied voxel off the wall";
    } else {
      ++free;
      EXPECT_LT(k.x, 15) << "free voxel on or behind the wall";
      EXPECT_GE(k.x, 2) << "free voxel behind the camera";
    }
  }
  // The wall patch seen: the frustum cross-section at 2.6 m is 1.625 x 1.19 m, about 9 x 7
  // voxels of 0.2 m; count the distinct endpoint voxels exactly.
  std::set<VoxelKey> ends;
  for (const Vec3d& p : test::unproject_depth(depth, K, T_W_C))
    ends.insert(g.key_of(p));
  EXPECT_EQ(occupied, ends.size());
  EXPECT_GT(free, occupied);
}

TEST(Integration, RayAlongAVoxelBoundaryTouchesOneRowOnly) {
  VoxelGrid g(box_config());
  // y = z = 1.0 are faces (k = 4); the ray belongs to the half-open row y = z = 4.
  ASSERT_TRUE(integrate_one(g, Vec3d(0.5, 1.0, 1.0), Vec3d(2.1, 1.0, 1.0)).ok());
  const auto known = known_voxels(g);
  EXPECT_EQ(known.size(), 7u);  // x = 2 .. 8
  for (const auto& [k, lo] : known) {
    EXPECT_EQ(k.y, 4);
    EXPECT_EQ(k.z, 4);
  }
  EXPECT_EQ(known.at(VoxelKey{8, 4, 4}), g.log_odds_hit());
}

TEST(Integration, EndpointExactlyOnAFaceHitsTheVoxelBeyondIt) {
  VoxelGrid g(box_config());
  ASSERT_TRUE(
      integrate_one(g, centre(1, 4, 4), Vec3d(2.0, 1.125, 1.125)).ok());  // x = 2.0: face of key 8
  const auto known = known_voxels(g);
  EXPECT_EQ(known.size(), 8u);
  EXPECT_EQ(known.at(VoxelKey{8, 4, 4}), g.log_odds_hit());
  EXPECT_EQ(known.at(VoxelKey{7, 4, 4}), g.log_odds_miss());
}

TEST(Integration, SensorInsideAnOccupiedVoxelClearsItOncePerScan) {
  VoxelGrid g(box_config());
  // Make voxel (4, 4, 4) occupied from outside: two hits.
  for (int i = 0; i < 2; ++i)
    ASSERT_TRUE(integrate_one(g, centre(1, 4, 4), centre(4, 4, 4)).ok());
  ASSERT_EQ(g.state(VoxelKey{4, 4, 4}), VoxelState::kOccupiedNormal);
  // Now the sensor sits inside it; 6 rays leave it in every direction: one miss in total.
  const std::vector<Vec3d> pts{centre(8, 4, 4), centre(0, 4, 4), centre(4, 8, 4),
                               centre(4, 0, 4), centre(4, 4, 7), centre(4, 4, 0)};
  ASSERT_TRUE(integrate_points(g, pts, centre(4, 4, 4), range(5.0)).ok());
  EXPECT_FLOAT_EQ(known_voxels(g).at(VoxelKey{4, 4, 4}), 2 * g.log_odds_hit() + g.log_odds_miss());
  // logit(0.65) * 2 + logit(0.4) = 0.833 < logit(0.7) = 0.847: one scan from inside frees it.
  EXPECT_EQ(g.state(VoxelKey{4, 4, 4}), VoxelState::kFree);
}

TEST(Integration, ZeroLengthRaysAreSkippedAndLeaveTheMapUnchanged) {
  VoxelGrid g(box_config());
  const auto before = io::encode_map(g);
  const std::vector<Vec3d> pts{centre(3, 3, 3), centre(3, 3, 3)};
  const IntegrationResult res = integrate_points(g, pts, centre(3, 3, 3), range(5.0));
  ASSERT_TRUE(res.ok());
  EXPECT_EQ(res.rays, 0u);
  EXPECT_EQ(res.rays_skipped, 2u);
  EXPECT_EQ(io::encode_map(g), before);
}

TEST(Integration, MaxRangeRaysAreFreeUpToTheRangeAndMarkNothingOccupied) {
  VoxelGrid g(box_config());
  // From x = 0.375 along +x with a 1 m range: cut at x = 1.375 (key 5), key 5 itself excluded.
  const IntegrationResult res = integrate_one(g, centre(1, 4, 4), centre(15, 4, 4), 1.0);
  ASSERT_TRUE(res.ok());
  EXPECT_EQ(res.rays_clipped_range, 1u);
  EXPECT_EQ(res.voxels_hit, 0u);
  const auto known = known_voxels(g);
  ASSERT_EQ(known.size(), 4u);
  for (int x = 1; x <= 4; ++x)
    EXPECT_EQ(known.at(VoxelKey{x, 4, 4}), g.log_odds_miss());
  // Exactly at the range the measurement counts (OctoMap: |p - o| <= maxrange).
  VoxelGrid h(box_config());
  ASSERT_TRUE(integrate_one(h, centre(1, 4, 4), centre(5, 4, 4), 1.0).ok());
  EXPECT_EQ(known_voxels(h).at(VoxelKey{5, 4, 4}), h.log_odds_hit());
}

TEST(Integration, EachVoxelIsUpdatedOncePerScanAndOccupiedWins) {
  VoxelGrid g(box_config());
  // Ray 1 ends in (4, 4, 4); ray 2 passes through it to (8, 4, 4); ray 3 repeats ray 2.
  const std::vector<Vec3d> pts{centre(4, 4, 4), centre(8, 4, 4), centre(8, 4, 4)};
  ASSERT_TRUE(integrate_points(g, pts, centre(1, 4, 4), range(5.0)).ok());
  const auto known = known_voxels(g);
  EXPECT_EQ(known.at(VoxelKey{4, 4, 4}), g.log_odds_hit());
  EXPECT_EQ(known.at(VoxelKey{8, 4, 4}), g.log_odds_hit());
  EXPECT_EQ(known.at(VoxelKey{6, 4, 4}), g.log_odds_miss());
}

TEST(Integration, RaysAreClippedToTheMapExtent) {
  VoxelGrid g(box_config());  // extent [-0.5, 4.5] x [-0.5, 4.5] x [-0.5, 2.5]
  const IntegrationResult res = integrate_one(g, centre(8, 8, 4), Vec3d(9.0, 1.125, 1.125), 10.0);
  ASSERT_TRUE(res.ok());
  EXPECT_EQ(res.rays_clipped_extent, 1u);
  EXPECT_EQ(res.voxels_hit, 0u);  // the endpoint is outside the extent: not stored
  for (const auto& [k, lo] : known_voxels(g))
    EXPECT_TRUE(g.in_extent(k));
}

// ---- the demo room: depth images, threads, counters ------------------------------------

struct DemoRoom {
  io::ScanDataset meta = test::demo_scan_metadata();
  std::vector<cv::Mat> depth = test::render_demo_scans(meta);
  [[nodiscard]] GridConfig grid_config() const {
    GridConfig c;
    c.resolution_m = meta.resolution_m;
    c.bounds = meta.bounds;
    return c;
  }
};

const DemoRoom& demo() {
  static const DemoRoom d;
  return d;
}

std::vector<std::vector<uint32_t>> integrate_demo(VoxelGrid& g) {
  std::vector<std::vector<uint32_t>> changed;
  for (std::size_t i = 0; i < demo().depth.size(); ++i) {
    const IntegrationResult res =
        integrate_depth(g, demo().depth[i], demo().meta.K, demo().meta.scans[i].T_W_C,
                        range(demo().meta.max_range_m));
    EXPECT_TRUE(res.ok()) << res.message;
    changed.push_back(res.blocks_changed);
  }
  return changed;
}

TEST(Integration, DepthImageAndPointCloudPathsGiveTheSameMap) {
  VoxelGrid a(demo().grid_config()), b(demo().grid_config());
  (void)integrate_demo(a);
  for (std::size_t i = 0; i < demo().depth.size(); ++i) {
    const Pose& T = demo().meta.scans[i].T_W_C;
    const auto pts = test::unproject_depth(demo().depth[i], demo().meta.K, T);
    ASSERT_TRUE(integrate_points(b, pts, T.translation(), range(demo().meta.max_range_m)).ok());
  }
  EXPECT_EQ(io::encode_map(a), io::encode_map(b));
}

// The fast kernel (slab walks, rays of a pixel tile sharing their walk) against the slow
// reference (per-ray traverse() into a std::map): equal voxel for voxel, as the exhaustive
// test (test_integration_exhaustive.cpp) shows the kernel is exact. Was "at most 1e-4 of the
// voxels differ" (2 of 25218); 0 is measured (issue 28).
TEST(Integration, FastKernelMatchesThePerRayDdaReference) {
  uint64_t compared = 0, differ = 0;
  for (const bool stride2 : {false, true}) {
    VoxelGrid fast(demo().grid_config()), ref(demo().grid_config());
    IntegrationConfig ic = range(demo().meta.max_range_m);
    ic.pixel_stride = stride2 ? 2 : 1;
    for (std::size_t i = 0; i < demo().depth.size(); ++i) {
      const Pose& T = demo().meta.scans[i].T_W_C;
      ASSERT_TRUE(integrate_depth(fast, demo().depth[i], demo().meta.K, T, ic).ok());
      cv::Mat strided = demo().depth[i].clone();
      for (int v = 0; v < strided.rows; ++v)
        for (int u = 0; u < strided.cols; ++u)
          if (u % ic.pixel_stride || v % ic.pixel_stride) strided.at<float>(v, u) = 0.0f;
      test::reference_integrate_points(ref, test::unproject_depth(strided, demo().meta.K, T),
                                       T.translation(), ic);
    }
    const test::VoxelDiff d = test::diff_maps(fast, ref);
    compared += d.compared;
    differ += d.differ;
  }
  std::printf("[ reference] fast kernel vs per-ray DDA: %llu of %llu voxels differ\n",
              static_cast<unsigned long long>(differ), static_cast<unsigned long long>(compared));
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(compared, 20000u);
}

TEST(Integration, MapIsBitIdenticalForOneAndTwoThreads) {
  VoxelGrid one(demo().grid_config()), two(demo().grid_config());
  std::vector<std::vector<uint32_t>> changed_one, changed_two;
  tbb::task_arena(1).execute([&] { changed_one = integrate_demo(one); });
  tbb::task_arena(2).execute([&] { changed_two = integrate_demo(two); });
  const auto bytes_one = io::encode_map(one), bytes_two = io::encode_map(two);
  EXPECT_EQ(bytes_one, bytes_two);
  EXPECT_EQ(changed_one, changed_two);
  // Block indices (allocation order) match too, not just the sorted file.
  ASSERT_EQ(one.num_blocks(), two.num_blocks());
  for (uint32_t i = 0; i < one.num_blocks(); ++i)
    EXPECT_EQ(one.block_key(i), two.block_key(i));
  std::printf("[ threads  ] %zu blocks, %zu bytes encoded, identical for 1 and 2 threads\n",
              one.num_blocks(), bytes_one.size());
}

TEST(Integration, IncrementalCountsMatchAFullRecount) {
  VoxelGrid g(demo().grid_config());
  (void)integrate_demo(g);
  VoxelCounts recount;
  g.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    if (!g.in_bounds(k)) return;
    if (s == VoxelState::kFree) ++recount.free;
    if (is_occupied(s)) ++recount.occupied;
  });
  EXPECT_EQ(g.counts_in_bounds().free, recount.free);
  EXPECT_EQ(g.counts_in_bounds().occupied, recount.occupied);
  const double eps = static_cast<double>(recount.free + recount.occupied) /
                     static_cast<double>(g.voxels_in_bounds());
  EXPECT_DOUBLE_EQ(g.explored_fraction(), eps);
  EXPECT_GT(eps, kMinExploredFraction);
  std::printf("[ counts   ] free %llu occupied %llu explored %.4f\n",
              static_cast<unsigned long long>(recount.free),
              static_cast<unsigned long long>(recount.occupied), eps);
}

TEST(Integration, BlocksChangedListsExactlyTheBlocksWhereOccupancyFlipped) {
  VoxelGrid g(demo().grid_config());
  for (std::size_t i = 0; i < demo().depth.size(); ++i) {
    std::map<VoxelKey, bool> before;
    g.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) { before[k] = is_occupied(s); });
    const IntegrationResult res =
        integrate_depth(g, demo().depth[i], demo().meta.K, demo().meta.scans[i].T_W_C, range(5.0));
    ASSERT_TRUE(res.ok());
    std::set<uint32_t> expected;
    g.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
      const auto it = before.find(k);
      const bool was = it != before.end() && it->second;
      if (was != is_occupied(s)) expected.insert(*g.block_index(block_of(k)));
    });
    EXPECT_EQ(std::vector<uint32_t>(expected.begin(), expected.end()), res.blocks_changed)
        << "scan " << i;
  }
}

// ---- bad input: a test per case; a rejected frame leaves the map byte-for-byte unchanged --

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    grid_ = std::make_unique<VoxelGrid>(demo().grid_config());
    ASSERT_TRUE(integrate_depth(*grid_, demo().depth[0], K(), pose(), range(5.0)).ok());
    before_ = io::encode_map(*grid_);
  }
  [[nodiscard]] const PinholeIntrinsics& K() const { return demo().meta.K; }
  [[nodiscard]] const Pose& pose() const { return demo().meta.scans[1].T_W_C; }
  [[nodiscard]] cv::Mat depth() const { return demo().depth[1].clone(); }
  void expect_rejected(const IntegrationResult& res, IntegrationStatus s) {
    EXPECT_EQ(res.status, s) << to_string(res.status) << ": " << res.message;
    EXPECT_FALSE(res.message.empty());
    EXPECT_EQ(io::encode_map(*grid_), before_) << "a rejected frame changed the map";
  }
  void expect_skipped(const cv::Mat& d, std::size_t bad_pixels) {
    const IntegrationResult ref = integrate_depth(*grid_, depth(), K(), pose(), range(5.0));
    SetUp();
    const IntegrationResult res = integrate_depth(*grid_, d, K(), pose(), range(5.0));
    ASSERT_TRUE(res.ok()) << res.message;
    EXPECT_EQ(res.rays_skipped, ref.rays_skipped + bad_pixels);
    EXPECT_EQ(res.rays + res.rays_skipped, static_cast<std::size_t>(K().width * K().height));
  }
  std::unique_ptr<VoxelGrid> grid_;
  std::vector<uint8_t> before_;
};

TEST_F(BadInput, NanDepthPixelsAreSkipped) {
  cv::Mat d = depth();
  d.at<float>(10, 10) = std::nanf("");
  d.at<float>(100, 200) = std::nanf("");
  expect_skipped(d, 2);
}

TEST_F(BadInput, InfiniteDepthPixelsAreSkipped) {
  cv::Mat d = depth();
  d.at<float>(5, 5) = std::numeric_limits<float>::infinity();
  d.at<float>(6, 5) = -std::numeric_limits<float>::infinity();
  expect_skipped(d, 2);
}

TEST_F(BadInput, ZeroAndNegativeDepthPixelsAreSkipped) {
  cv::Mat d = depth();
  d.at<float>(20, 30) = 0.0f;
  d.at<float>(21, 30) = -1.5f;
  d.at<float>(22, 30) = -0.0f;
  expect_skipped(d, 3);
}

TEST_F(BadInput, NanPoseIsRejected) {
  Pose T = pose();
  T.translation().x() = std::nan("");
  expect_rejected(integrate_depth(*grid_, depth(), K(), T, range(5.0)),
                  IntegrationStatus::kInvalidPose);
}

TEST_F(BadInput, InfinitePoseIsRejected) {
  Pose T = pose();
  T.linear()(1, 2) = std::numeric_limits<double>::infinity();
  expect_rejected(integrate_depth(*grid_, depth(), K(), T, range(5.0)),
                  IntegrationStatus::kInvalidPose);
}

TEST_F(BadInput, NonRigidPoseIsRejected) {
  Pose T = pose();
  T.linear() *= 1.01;  // scaled
  expect_rejected(integrate_depth(*grid_, depth(), K(), T, range(5.0)),
                  IntegrationStatus::kInvalidPose);
}

TEST_F(BadInput, NanSensorOriginIsRejected) {
  const std::vector<Vec3d> pts{Vec3d(1, 1, 1)};
  expect_rejected(integrate_points(*grid_, pts, Vec3d(std::nan(""), 0, 0), range(5.0)),
                  IntegrationStatus::kInvalidPose);
}

TEST_F(BadInput, ZeroFocalLengthIsRejected) {
  PinholeIntrinsics k = K();
  k.fx = 0.0;
  expect_rejected(integrate_depth(*grid_, depth(), k, pose(), range(5.0)),
                  IntegrationStatus::kInvalidIntrinsics);
}

TEST_F(BadInput, NegativeFocalLengthIsRejected) {
  PinholeIntrinsics k = K();
  k.fy = -230.0;
  expect_rejected(integrate_depth(*grid_, depth(), k, pose(), range(5.0)),
                  IntegrationStatus::kInvalidIntrinsics);
}

TEST_F(BadInput, NonFiniteIntrinsicsAreRejected) {
  PinholeIntrinsics k = K();
  k.cx = std::nan("");
  expect_rejected(integrate_depth(*grid_, depth(), k, pose(), range(5.0)),
                  IntegrationStatus::kInvalidIntrinsics);
  k = K();
  k.fx = std::numeric_limits<double>::infinity();
  expect_rejected(integrate_depth(*grid_, depth(), k, pose(), range(5.0)),
                  IntegrationStatus::kInvalidIntrinsics);
}

TEST_F(BadInput, WrongImageSizeIsRejected) {
  cv::Mat d;
  cv::Mat(depth(), cv::Rect(0, 0, K().width - 1, K().height)).copyTo(d);
  expect_rejected(integrate_depth(*grid_, d, K(), pose(), range(5.0)),
                  IntegrationStatus::kInvalidImage);
}

TEST_F(BadInput, WrongImageTypeIsRejected) {
  cv::Mat d;
  depth().convertTo(d, CV_16UC1, 1000.0);
  expect_rejected(integrate_depth(*grid_, d, K(), pose(), range(5.0)),
                  IntegrationStatus::kInvalidImage);
}

TEST_F(BadInput, EmptyImageIsRejected) {
  expect_rejected(integrate_depth(*grid_, cv::Mat(), K(), pose(), range(5.0)),
                  IntegrationStatus::kInvalidImage);
}

TEST_F(BadInput, EmptyCloudIsANoOp) {
  const IntegrationResult res = integrate_points(*grid_, {}, Vec3d(1, 1, 1), range(5.0));
  EXPECT_TRUE(res.ok());
  EXPECT_EQ(res.rays, 0u);
  EXPECT_EQ(io::encode_map(*grid_), before_);
}

TEST_F(BadInput, NonFinitePointsAreSkipped) {
  const std::vector<Vec3d> pts{Vec3d(std::nan(""), 1, 1),
                               Vec3d(1, std::numeric_limits<double>::infinity(), 1)};
  const IntegrationResult res = integrate_points(*grid_, pts, Vec3d(1, 1, 1), range(5.0));
  EXPECT_TRUE(res.ok());
  EXPECT_EQ(res.rays_skipped, 2u);
  EXPECT_EQ(io::encode_map(*grid_), before_);
}

TEST_F(BadInput, EndpointsFarOutsideTheBoundsAreCutToTheRange) {
  // 1e300 m away (its squared norm overflows): the ray still runs 5 m along +x, free only.
  VoxelGrid g(demo().grid_config());
  const std::vector<Vec3d> pts{Vec3d(1e300, 3.1, 1.1), Vec3d(-1e300, 3.1, 1.1)};
  const IntegrationResult res = integrate_points(g, pts, Vec3d(4.1, 3.1, 1.1), range(2.0));
  ASSERT_TRUE(res.ok()) << res.message;
  EXPECT_EQ(res.rays, 2u);
  EXPECT_EQ(res.rays_clipped_range, 2u);
  EXPECT_EQ(res.voxels_hit, 0u);
  // 4.1 +- 2.0: from key 10 (cut at 2.1) to key 30 (cut at 6.1), cut voxels excluded.
  EXPECT_EQ(res.voxels_miss, 19u);
  for (int32_t x = 11; x <= 29; ++x)
    EXPECT_EQ(g.state(VoxelKey{x, 15, 5}), VoxelState::kFree) << x;
}

TEST_F(BadInput, BadRangeConfigIsRejected) {
  for (double r : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()})
    expect_rejected(integrate_depth(*grid_, depth(), K(), pose(), range(r)),
                    IntegrationStatus::kInvalidConfig);
  IntegrationConfig c = range(5.0);
  c.pixel_stride = 0;
  expect_rejected(integrate_depth(*grid_, depth(), K(), pose(), c),
                  IntegrationStatus::kInvalidConfig);
  c = range(5.0);
  c.min_range_m = 6.0;
  expect_rejected(integrate_depth(*grid_, depth(), K(), pose(), c),
                  IntegrationStatus::kInvalidConfig);
}

TEST(GridConfigValidation, ResolutionZeroNegativeTinyOrAbsurdlyLargeThrowsNamingTheField) {
  GridConfig c = box_config();
  for (double r :
       {0.0, -0.2, 1e-5, 3.0, 1e9, std::numeric_limits<double>::infinity(), std::nan("")}) {
    c.resolution_m = r;
    try {
      VoxelGrid g(c);
      ADD_FAILURE() << "accepted resolution " << r;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("resolution_m"), std::string::npos) << e.what();
    }
  }
}

TEST(MemoryCap, AScanThatWouldExceedTheCapIsRejectedAndTheMapUnchanged) {
  GridConfig c = demo().grid_config();
  c.max_memory_bytes = 10 * VoxelGrid::bytes_per_block();
  VoxelGrid g(c);
  const auto empty = io::encode_map(g);
  const IntegrationResult res =
      integrate_depth(g, demo().depth[0], demo().meta.K, demo().meta.scans[0].T_W_C, range(5.0));
  EXPECT_EQ(res.status, IntegrationStatus::kMemoryCapExceeded) << res.message;
  EXPECT_EQ(g.num_blocks(), 0u);
  EXPECT_EQ(io::encode_map(g), empty);
  // A cap large enough for the scan admits it, and the blocks stay within the cap.
  c.max_memory_bytes = 40 * VoxelGrid::bytes_per_block();
  VoxelGrid h(c);
  const IntegrationResult ok =
      integrate_depth(h, demo().depth[0], demo().meta.K, demo().meta.scans[0].T_W_C, range(5.0));
  ASSERT_TRUE(ok.ok()) << ok.message;
  EXPECT_LE(h.num_blocks() * VoxelGrid::bytes_per_block(), c.max_memory_bytes);
  std::printf("[ memcap   ] scan 0 needs %zu blocks (%zu bytes)\n", h.num_blocks(),
              h.num_blocks() * VoxelGrid::bytes_per_block());
}

}  // namespace
}  // namespace vsep
