// Saliency projection (eq. 6-7) and inhibition of return on hand-made and analytic scenes.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <opencv2/core.hpp>
#include <optional>
#include <tuple>
#include <vector>

#include "support/mapping_scenes.hpp"
#include "vsep/kernels/inhibition.hpp"
#include "vsep/kernels/map_scene.hpp"
#include "vsep/kernels/saliency_projection.hpp"

namespace vsep {
namespace {

// The predicted inhibition frame needs log(S_m / S^IOR) / beta clear of an integer by this much.
constexpr double kMinTieMargin = 1e-6;
// Inhibition is seen at the first frame after the predicted time: one 4 Hz frame at most.
constexpr double kFramePeriod_s = 0.25;

// ---- eq. (6) and (7) on a hand-made image ---------------------------------------------
//
// A camera at (0.1, 0.1, 0.1) looking along world +z (T_W_C = identity) at a wall of
// voxels in the layer z = [2.0, 2.2). The image is one row of 8 pixels; with fx = 38 and
// cx = 3.5, pixel u lands at x = 0.1 + 0.05 (u - 3.5) on the wall, i.e. pixels 0-1 on
// voxel x = -1, pixels 2-5 on voxel x = 0, pixels 6-7 on voxel x = 1.

struct HandMade {
  VoxelGrid grid;
  MapScene scene;
  SaliencyObservation obs;

  HandMade() : grid(config()) {
    test::set_occupied_box(grid, {-3, -1, 10}, {3, 1, 10});
    scene.build(grid);
    obs.K = {38.0, 38.0, 3.5, 0.0, 8, 1};
    obs.T_W_C = Pose::Identity();
    obs.T_W_C.translation() = Vec3d(0.1, 0.1, 0.1);
  }
  static GridConfig config() {
    GridConfig c;
    c.resolution_m = 0.2;
    c.bounds = {Vec3d(-1, -1, 0), Vec3d(1, 1, 2.4)};
    return c;
  }
  ProjectionResult frame(std::initializer_list<uint8_t> pixels, const SaliencyMappingConfig& c,
                         float clock) {
    obs.saliency = cv::Mat(1, 8, CV_8UC1);
    int u = 0;
    for (const uint8_t p : pixels)
      obs.saliency.at<uint8_t>(0, u++) = p;
    return project_saliency(grid, scene, obs, c, clock);
  }
  [[nodiscard]] float s(int32_t x) const { return block(x).saliency[ui(x)]; }
  [[nodiscard]] SaliencyState label(int32_t x) const { return block(x).saliency_state[ui(x)]; }
  [[nodiscard]] float since(int32_t x) const { return block(x).salient_since[ui(x)]; }
  [[nodiscard]] uint16_t observations(int32_t x) const { return block(x).observations[ui(x)]; }

 private:
  static std::size_t ui(int32_t x) {
    return static_cast<std::size_t>(local_index(VoxelKey{x, 0, 10}));
  }
  [[nodiscard]] const VoxelBlock& block(int32_t x) const {
    return *grid.find_block(block_of(VoxelKey{x, 0, 10}));
  }
};

SaliencyMappingConfig every_pixel(float gamma) {
  SaliencyMappingConfig c;
  c.gamma = gamma;
  c.full_res_pixel_stride = 1;
  return c;
}

TEST(SaliencyProjection, Eq6IsTheMeanAndEq7BlendsWithGamma) {
  HandMade h;
  const SaliencyMappingConfig c = every_pixel(0.7f);
  const ProjectionResult r1 = h.frame({10, 20, 30, 40, 50, 60, 70, 200}, c, 0.0f);
  ASSERT_TRUE(r1.ok()) << r1.message;
  EXPECT_EQ(r1.rays, 8u);
  EXPECT_EQ(r1.rays_hit, 8u);
  EXPECT_EQ(r1.voxels_observed, 3u);
  EXPECT_EQ(r1.voxels_first_seen, 3u);
  // eq. (6), first observation: S_m <- S_proj.
  EXPECT_EQ(h.s(-1), 15.0f);  // (10 + 20) / 2
  EXPECT_EQ(h.s(0), 45.0f);   // (30 + 40 + 50 + 60) / 4
  EXPECT_EQ(h.s(1), 135.0f);  // (70 + 200) / 2
  EXPECT_EQ(h.label(-1), SaliencyState::kNormal);
  EXPECT_EQ(h.label(1), SaliencyState::kSalient);
  EXPECT_EQ(h.since(1), 0.0f);
  EXPECT_TRUE(std::isnan(h.since(0)));
  EXPECT_EQ(r1.voxels_became_salient, 1u);
  EXPECT_EQ(h.grid.salient_voxels().size(), 1u);

  const ProjectionResult r2 = h.frame({110, 130, 0, 0, 100, 100, 0, 0}, c, 1.0f);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2.voxels_first_seen, 0u);
  // eq. (7): S_m + gamma (S_proj - S_m), S_proj = 120, 50, 0.
  EXPECT_FLOAT_EQ(h.s(-1), 15.0f + 0.7f * (120.0f - 15.0f));  // 88.5
  EXPECT_FLOAT_EQ(h.s(0), 45.0f + 0.7f * (50.0f - 45.0f));    // 48.5
  EXPECT_FLOAT_EQ(h.s(1), 135.0f + 0.7f * (0.0f - 135.0f));   // 40.5
  EXPECT_EQ(h.label(1), SaliencyState::kNormal);              // below S^thres again
  EXPECT_EQ(h.since(1), 0.0f);                                // keeps the first stamp
  EXPECT_TRUE(h.grid.salient_voxels().empty());
  EXPECT_EQ(h.observations(-1), 2u);
  EXPECT_EQ(h.observations(0), 2u);
  EXPECT_EQ(h.grid.counts_in_bounds().salient, 0u);
}

TEST(SaliencyProjection, GammaZeroKeepsTheFirstImpressionGammaOneTheLatest) {
  for (const float gamma : {0.0f, 1.0f}) {
    HandMade h;
    const SaliencyMappingConfig c = every_pixel(gamma);
    ASSERT_TRUE(h.frame({10, 20, 30, 40, 50, 60, 70, 200}, c, 0.0f).ok());
    ASSERT_TRUE(h.frame({110, 130, 0, 0, 100, 100, 0, 0}, c, 1.0f).ok());
    if (gamma == 0.0f) {
      EXPECT_EQ(h.s(-1), 15.0f);
      EXPECT_EQ(h.s(0), 45.0f);
      EXPECT_EQ(h.s(1), 135.0f);
      EXPECT_EQ(h.label(1), SaliencyState::kSalient);
    } else {
      EXPECT_EQ(h.s(-1), 120.0f);
      EXPECT_EQ(h.s(0), 50.0f);
      EXPECT_EQ(h.s(1), 0.0f);
      EXPECT_EQ(h.label(1), SaliencyState::kNormal);
    }
  }
}

TEST(SaliencyProjection, PixelsBelowTheMinimumDoNotEnterEq6) {
  HandMade h;
  SaliencyMappingConfig c = every_pixel(0.7f);
  c.min_pixel_value = 125.0f;
  const ProjectionResult r = h.frame({10, 20, 130, 40, 150, 60, 70, 200}, c, 0.0f);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.rays, 3u);  // 130, 150, 200: the others are not cast
  EXPECT_EQ(r.voxels_observed, 2u);
  EXPECT_EQ(h.s(0), 140.0f);  // (130 + 150) / 2, the 40 and 60 left out
  EXPECT_EQ(h.s(1), 200.0f);
  EXPECT_EQ(h.observations(-1), 0u);  // no pixel of voxel -1 reached the minimum
  EXPECT_EQ(h.label(0), SaliencyState::kSalient);
  EXPECT_EQ(h.label(1), SaliencyState::kSalient);
}

TEST(SaliencyProjection, StickySalientVoxelsKeepValueAndLabelUntilInhibited) {
  HandMade h;
  SaliencyMappingConfig c = every_pixel(0.7f);
  c.sticky_salient = true;
  ASSERT_TRUE(h.frame({10, 20, 30, 40, 50, 60, 70, 200}, c, 0.0f).ok());
  ASSERT_EQ(h.label(1), SaliencyState::kSalient);  // 135
  const ProjectionResult r = h.frame({110, 130, 0, 0, 100, 100, 0, 0}, c, 1.0f);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(h.s(1), 135.0f);  // not pulled to 40.5 by eq. (7)
  EXPECT_EQ(h.label(1), SaliencyState::kSalient);
  EXPECT_EQ(h.since(1), 0.0f);
  EXPECT_EQ(h.observations(1), 2u);  // still observed
  EXPECT_EQ(h.grid.salient_voxels().size(), 1u);
  // Voxels that are not salient follow eq. (7) as before.
  EXPECT_FLOAT_EQ(h.s(-1), 15.0f + 0.7f * (120.0f - 15.0f));
  EXPECT_FLOAT_EQ(h.s(0), 45.0f + 0.7f * (50.0f - 45.0f));
}

// ---- background spill (SaliencyMappingConfig::spill_radius_px) --------------------------

/// The rule as saliency_projection.hpp states it, by brute force: a salient sample (value >=
/// 125 with a hit) at distance d is rejected iff d > ratio near + tol or d lies outside
/// [m / ratio - tol, ratio m + tol], near and m the minimum and the (upper) median of the
/// salient samples' distances in the (2r+1)^2 window, clipped at the grid's border.
std::vector<uint8_t> spill_by_definition(const std::vector<std::optional<MapHit>>& hits,
                                         std::vector<uint8_t> values, int rows, int cols, int r,
                                         float ratio, float tol) {
  std::vector<uint8_t> out = values;
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      const auto i = static_cast<std::size_t>(y * cols + x);
      if (values[i] < 125 || !hits[i]) continue;
      std::vector<float> w;
      for (int yy = std::max(0, y - r); yy <= std::min(rows - 1, y + r); ++yy)
        for (int xx = std::max(0, x - r); xx <= std::min(cols - 1, x + r); ++xx) {
          const auto j = static_cast<std::size_t>(yy * cols + xx);
          if (values[j] >= 125 && hits[j]) w.push_back(hits[j]->distance_m);
        }
      std::sort(w.begin(), w.end());
      const float d = hits[i]->distance_m, near = w.front(), m = w[w.size() / 2];
      if (d > ratio * near + tol || d > ratio * m + tol || d < m / ratio - tol) out[i] = 0;
    }
  return out;
}

TEST(SaliencyProjection, SpillRuleMatchesItsDefinitionOnRandomGrids) {
  cv::RNG rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const int rows = 3 + rng.uniform(0, 20), cols = 3 + rng.uniform(0, 30);
    const int radius = 1 + rng.uniform(0, 4);
    const auto n = static_cast<std::size_t>(rows * cols);
    std::vector<std::optional<MapHit>> hits(n);
    std::vector<uint8_t> values(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      if (rng.uniform(0.0, 1.0) < 0.9)  // a few rays hit nothing
        hits[i] = MapHit{VoxelKey{0, 0, 0}, static_cast<float>(rng.uniform(0.5, 6.0))};
      values[i] = rng.uniform(0.0, 1.0) < 0.4 ? static_cast<uint8_t>(rng.uniform(1, 256)) : 0;
    }
    std::vector<uint8_t> got = values;
    const std::size_t rejected =
        reject_spill(hits, got, static_cast<std::size_t>(rows), static_cast<std::size_t>(cols),
                     radius, 1.1, 0.2f, 125.0f);
    const std::vector<uint8_t> want =
        spill_by_definition(hits, values, rows, cols, radius, 1.1f, 0.2f);
    EXPECT_EQ(got, want) << "trial " << trial;
    std::size_t zeroed = 0;
    for (std::size_t i = 0; i < n; ++i)
      zeroed += (values[i] != got[i]) ? 1 : 0;
    EXPECT_EQ(rejected, zeroed);
  }
  EXPECT_EQ(spill_radius_samples(0.0, 0.25, 1), 0);
  EXPECT_EQ(spill_radius_samples(32.0, 0.25, 1), 8);
  EXPECT_EQ(spill_radius_samples(32.0, 1.0, 5), 6);
  EXPECT_EQ(spill_radius_samples(1.0, 0.25, 1), 1);  // at least one sample
}

TEST(SaliencyProjection, PixelStrideFollowsTheRenderScale) {
  EXPECT_EQ(pixel_stride_for_scale(5, 1.0), 5);
  EXPECT_EQ(pixel_stride_for_scale(5, 0.5), 3);
  EXPECT_EQ(pixel_stride_for_scale(5, 0.25), 1);
  EXPECT_EQ(pixel_stride_for_scale(5, 0.1), 1);
  HandMade h;
  SaliencyMappingConfig c;  // full_res_pixel_stride 5 at render scale 1: pixels 0 and 5
  const ProjectionResult r = h.frame({10, 20, 30, 40, 50, 60, 70, 200}, c, 0.0f);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.pixel_stride, 5);
  EXPECT_EQ(r.rays, 2u);
  EXPECT_EQ(h.s(-1), 10.0f);
  EXPECT_EQ(h.s(0), 60.0f);
  EXPECT_EQ(h.label(1), SaliencyState::kNone);
  EXPECT_EQ(h.observations(1), 0u);
}

TEST(SaliencyProjection, RejectsBadInputAndLeavesTheMapUnchanged) {
  HandMade h;
  const SaliencyMappingConfig c = every_pixel(0.7f);
  ASSERT_TRUE(h.frame({10, 20, 30, 40, 50, 60, 70, 200}, c, 0.0f).ok());
  const float before = h.s(0);
  auto bad = h.obs;
  bad.T_W_C.translation().x() = std::nan("");
  EXPECT_EQ(project_saliency(h.grid, h.scene, bad, c, 1.0f).status, ProjectionStatus::kInvalidPose);
  bad = h.obs;
  bad.saliency = cv::Mat(1, 8, CV_32FC1, cv::Scalar(1.0f));
  EXPECT_EQ(project_saliency(h.grid, h.scene, bad, c, 1.0f).status,
            ProjectionStatus::kInvalidImage);
  bad = h.obs;
  bad.saliency = cv::Mat(2, 8, CV_8UC1, cv::Scalar(255));
  EXPECT_EQ(project_saliency(h.grid, h.scene, bad, c, 1.0f).status,
            ProjectionStatus::kInvalidImage);
  bad = h.obs;
  bad.K.fx = 0.0;
  EXPECT_EQ(project_saliency(h.grid, h.scene, bad, c, 1.0f).status,
            ProjectionStatus::kInvalidIntrinsics);
  EXPECT_EQ(project_saliency(h.grid, h.scene, h.obs, c, std::nanf("")).status,
            ProjectionStatus::kInvalidClock);
  SaliencyMappingConfig bad_c = c;
  bad_c.gamma = 1.5f;
  EXPECT_EQ(project_saliency(h.grid, h.scene, h.obs, bad_c, 1.0f).status,
            ProjectionStatus::kInvalidConfig);
  EXPECT_EQ(h.s(0), before);
  EXPECT_EQ(h.observations(0), 1u);
}

TEST(SaliencyMappingConfig, ValidationNamesTheField) {
  SaliencyMappingConfig c;
  EXPECT_NO_THROW(validate(c));
  c.beta = -1.0;
  try {
    validate(c);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("beta"), std::string::npos) << e.what();
  }
  c = {};
  c.full_res_pixel_stride = 0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.s_thres = 300.0f;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

// ---- a wall with a poster -------------------------------------------------------------
//
// r = 0.2 m. A wall of voxels at x = [3.0, 3.2) spanning y = [-0.4, 4.4), z = [-0.2, 3.2);
// a poster painted on it at y = [1.6, 2.4), z = [1.0, 1.8); a second poster at
// y = [0.0, 0.6), z = [0.8, 1.6), hidden behind an occluder at x = [2.0, 2.2),
// y = [0.6, 1.4), z = [0.6, 2.0) as seen from the camera at (1.0, 2.0, 1.4) looking
// along +x. The synthetic saliency image is 255 wherever the pixel's ray line meets either
// poster rectangle on the plane x = 3.0 (ignoring the occluder) and 40 elsewhere. Pixel
// rays never hit voxel boundaries (the pixel grid is offset by half a pixel from them).

constexpr VoxelKey kPosterLo{15, 8, 5}, kPosterHi{15, 11, 8};
constexpr VoxelKey kHiddenLo{15, 0, 4}, kHiddenHi{15, 2, 7};

bool in_box(const VoxelKey& k, const VoxelKey& lo, const VoxelKey& hi) {
  return k.x >= lo.x && k.y >= lo.y && k.z >= lo.z && k.x <= hi.x && k.y <= hi.y && k.z <= hi.z;
}

struct PosterWall {
  VoxelGrid grid;
  MapScene scene;
  SaliencyObservation obs;

  PosterWall() : grid(config()) {
    test::set_occupied_box(grid, {15, -2, -1}, {15, 21, 15});  // wall incl. both posters
    test::set_occupied_box(grid, {10, 3, 3}, {10, 6, 9});      // occluder
    scene.build(grid);
    obs.K = {30.0, 30.0, 31.5, 23.5, 64, 48};
    Pose T = Pose::Identity();
    T.linear().col(0) = -Vec3d::UnitY();  // optical x = world -y
    T.linear().col(1) = -Vec3d::UnitZ();  // optical y = world -z
    T.linear().col(2) = Vec3d::UnitX();   // optical z = world +x
    T.translation() = Vec3d(1.0, 2.0, 1.4);
    obs.T_W_C = T;
    obs.saliency = cv::Mat(obs.K.height, obs.K.width, CV_8UC1);
    for (int v = 0; v < obs.K.height; ++v)
      for (int u = 0; u < obs.K.width; ++u) {
        const Vec3d d = T.linear() * obs.K.unproject(u, v);
        const Vec3d p = T.translation() + d * ((3.0 - T.translation().x()) / d.x());
        const bool poster = p.y() > 1.6 && p.y() < 2.4 && p.z() > 1.0 && p.z() < 1.8;
        const bool hidden = p.y() > 0.0 && p.y() < 0.6 && p.z() > 0.8 && p.z() < 1.6;
        obs.saliency.at<uint8_t>(v, u) = (poster || hidden) ? 255 : 40;
      }
  }
  static GridConfig config() {
    GridConfig c;
    c.resolution_m = 0.2;
    c.bounds = {Vec3d(0, -0.4, -0.2), Vec3d(3.4, 4.4, 3.2)};
    return c;
  }
};

SaliencyMappingConfig poster_config() {
  SaliencyMappingConfig c;
  c.full_res_pixel_stride = 1;
  return c;
}

TEST(SaliencyMapping, PosterBecomesSalientWallStaysNormalHiddenPosterGetsNothing) {
  PosterWall w;
  const SaliencyMappingConfig c = poster_config();
  ASSERT_TRUE(project_saliency(w.grid, w.scene, w.obs, c, 0.0f).ok());
  int poster = 0, wall_seen = 0, hidden = 0, occluder_seen = 0;
  w.grid.for_each_block([&](const BlockKey& bk, const VoxelBlock& b) {
    for (int i = 0; i < kBlockVoxels; ++i) {
      const VoxelKey k = voxel_of(bk, i);
      const auto ui = static_cast<std::size_t>(i);
      if (!is_occupied(w.grid.state_in(b, i))) continue;
      if (in_box(k, kHiddenLo, kHiddenHi)) {
        ++hidden;
        EXPECT_EQ(b.saliency_state[ui], SaliencyState::kNone);
        EXPECT_EQ(b.observations[ui], 0u);
      } else if (in_box(k, kPosterLo, kPosterHi)) {
        ++poster;
        EXPECT_EQ(b.saliency_state[ui], SaliencyState::kSalient);
        EXPECT_EQ(b.saliency[ui], 255.0f);
      } else if (k.x == 15 && b.observations[ui] > 0) {
        ++wall_seen;
        EXPECT_EQ(b.saliency_state[ui], SaliencyState::kNormal);
        EXPECT_EQ(b.saliency[ui], 40.0f);
      } else if (k.x == 10 && b.observations[ui] > 0) {
        ++occluder_seen;
      }
    }
  });
  EXPECT_EQ(poster, 16);
  EXPECT_EQ(hidden, 12);
  EXPECT_GT(wall_seen, 200);
  EXPECT_GT(occluder_seen, 10);
  EXPECT_EQ(w.grid.counts_in_bounds().salient, w.grid.salient_voxels().size());
}

/// PosterWall's view with the occluder (x = 2.0-2.2 m, y 0.6-1.4, z 0.6-2.0) salient: the
/// saliency image is 255 on the occluder's silhouette grown by `grow_px` pixels, as a blurred
/// saliency map spills past an object's edge, and 0 elsewhere.
void salient_occluder_with_spill(PosterWall& w, int grow_px) {
  cv::Mat silhouette(w.obs.K.height, w.obs.K.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < w.obs.K.height; ++v)
    for (int u = 0; u < w.obs.K.width; ++u) {
      const Vec3d d = w.obs.T_W_C.linear() * w.obs.K.unproject(u, v);
      const Vec3d p =
          w.obs.T_W_C.translation() + d * ((2.0 - w.obs.T_W_C.translation().x()) / d.x());
      if (p.y() > 0.6 && p.y() < 1.4 && p.z() > 0.6 && p.z() < 2.0)
        silhouette.at<uint8_t>(v, u) = 255;
    }
  w.obs.saliency = silhouette.clone();
  for (int v = 0; v < w.obs.K.height; ++v)
    for (int u = 0; u < w.obs.K.width; ++u)
      for (int dv = -grow_px; dv <= grow_px; ++dv)
        for (int du = -grow_px; du <= grow_px; ++du) {
          const int vv = v + dv, uu = u + du;
          if (vv >= 0 && uu >= 0 && vv < w.obs.K.height && uu < w.obs.K.width &&
              silhouette.at<uint8_t>(vv, uu) > 0)
            w.obs.saliency.at<uint8_t>(v, u) = 255;
        }
}

TEST(SaliencyMapping, SpillPastAnObjectsSilhouetteLabelsTheWallUnlessRejected) {
  // Salient wall voxels (x = 15) with and without the rule; the occluder (x = 10) stays
  // salient either way.
  const auto run = [](double spill_radius_px) {
    PosterWall w;
    salient_occluder_with_spill(w, 4);
    SaliencyMappingConfig c = poster_config();
    c.spill_radius_px = spill_radius_px;
    const ProjectionResult r = project_saliency(w.grid, w.scene, w.obs, c, 0.0f);
    EXPECT_TRUE(r.ok()) << r.message;
    int wall = 0, occluder = 0;
    for (const VoxelKey& k : w.grid.salient_voxels()) {
      wall += k.x == 15 ? 1 : 0;
      occluder += k.x == 10 ? 1 : 0;
    }
    return std::tuple{wall, occluder, r.samples_spill};
  };
  const auto [wall_off, occluder_off, spill_off] = run(0.0);
  const auto [wall_on, occluder_on, spill_on] = run(8.0);  // 8 samples at stride 1, scale 1
  // 4 px of spill (0.27 m on the wall, which is twice as far as the occluder) cover a ring
  // of 0.2 m wall voxels around the occluder's shadow, where it is not hidden by it.
  EXPECT_GE(wall_off, 6);
  EXPECT_EQ(spill_off, 0u);
  EXPECT_EQ(wall_on, 0);
  EXPECT_GT(spill_on, 0u);
  EXPECT_EQ(occluder_on, occluder_off);
  EXPECT_GT(occluder_on, 10);
}

TEST(SaliencyMapping, SpillRuleChangesNothingForAPosterFlatOnTheWall) {
  // PosterWall: 255 on the posters (at the wall's depth), 40 on the rest of the wall. Some
  // poster pixels' rays hit the occluder's edge first, so three occluder voxels are salient
  // too, with or without the rule: the samples there are the majority of their window.
  const auto salient_with = [](double spill_radius_px) {
    PosterWall w;
    SaliencyMappingConfig c = poster_config();
    c.spill_radius_px = spill_radius_px;
    const ProjectionResult r = project_saliency(w.grid, w.scene, w.obs, c, 0.0f);
    EXPECT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(r.samples_spill, 0u);
    std::vector<VoxelKey> keys(w.grid.salient_voxels().begin(), w.grid.salient_voxels().end());
    std::sort(keys.begin(), keys.end());
    return keys;
  };
  const std::vector<VoxelKey> off = salient_with(0.0), on = salient_with(8.0);
  EXPECT_EQ(on, off);
  const auto poster = std::count_if(
      on.begin(), on.end(), [](const VoxelKey& k) { return in_box(k, kPosterLo, kPosterHi); });
  EXPECT_EQ(poster, 16);
}

/// The first frame k at which a voxel salient since frame 0 with constant S_m is inhibited:
/// the smallest k with S_m exp(-beta k) < S^IOR.
int predicted_inhibition_frame(double s_m, const SaliencyMappingConfig& c) {
  const double k_exact = std::log(s_m / c.s_ior) / c.beta;
  EXPECT_GT(k_exact - std::floor(k_exact), kMinTieMargin) << "a tie: pick another beta";
  return static_cast<int>(std::floor(k_exact)) + 1;
}

TEST(SaliencyMapping, PosterIsInhibitedInTheFrameCountPredictedByBeta) {
  PosterWall w;
  const SaliencyMappingConfig c = poster_config();
  // The same view every frame: S_proj is the same each frame, so eq. (7) keeps S_m
  // constant (255 on the poster; the occluder's edge voxels that mix bright and dark
  // pixels have their own constant values and so their own predicted frames).
  const int poster_frame = predicted_inhibition_frame(255.0, c);
  std::printf("predicted inhibition frame of the poster: %d (beta %.4g, S^IOR %.0f)\n",
              poster_frame, c.beta, c.s_ior);
  IorClock clock(IorClockUnit::kSaliencyFrames);
  std::vector<std::pair<VoxelKey, int>> expected;  // salient voxel -> predicted frame
  for (int frame = 0; frame <= poster_frame + 2; ++frame) {
    const float now = *clock.tick(0.25 * frame);
    ASSERT_EQ(now, static_cast<float>(frame));
    ASSERT_TRUE(project_saliency(w.grid, w.scene, w.obs, c, now).ok());
    if (frame == 0) {
      for (const VoxelKey& k : w.grid.salient_voxels()) {
        const float s_m =
            w.grid.find_block(block_of(k))->saliency[static_cast<std::size_t>(local_index(k))];
        expected.emplace_back(k, predicted_inhibition_frame(s_m, c));
      }
    }
    (void)apply_inhibition(w.grid, c, now);
    for (const auto& [k, at] : expected)
      ASSERT_EQ(w.grid.state(k),
                frame < at ? VoxelState::kOccupiedSalient : VoxelState::kOccupiedInhibited)
          << "voxel " << k.x << "," << k.y << "," << k.z << " frame " << frame << " predicted "
          << at;
  }
  int poster = 0;
  for (const auto& [k, at] : expected)
    poster += in_box(k, kPosterLo, kPosterHi) && at == poster_frame ? 1 : 0;
  EXPECT_EQ(poster, 16);
  EXPECT_GT(expected.size(), 16u);  // the occluder's bright edge voxels too
  EXPECT_TRUE(w.grid.salient_voxels().empty());
  EXPECT_EQ(w.grid.counts_in_bounds().inhibited, expected.size());
  EXPECT_EQ(w.grid.find_block(block_of(kPosterLo))
                ->observations[static_cast<std::size_t>(local_index(kPosterLo))],
            static_cast<uint16_t>(poster_frame + 3));
  // Inhibited is final: more frames with the poster still bright do not bring it back.
  for (int frame = 0; frame < 3; ++frame)
    ASSERT_TRUE(project_saliency(w.grid, w.scene, w.obs, c, 1e4f).ok());
  EXPECT_TRUE(w.grid.salient_voxels().empty());
}

TEST(SaliencyMapping, ClockInSecondsDecaysByTime) {
  PosterWall w;
  SaliencyMappingConfig c = poster_config();
  c.clock_unit = IorClockUnit::kSeconds;
  c.beta = 0.05;  // per second
  IorClock clock(c.clock_unit);
  const double predicted_s = std::log(255.0 / c.s_ior) / c.beta;  // 14.26 s
  const VoxelKey poster{15, 9, 6};
  double inhibited_s = -1.0;
  for (int frame = 0; frame < 80; ++frame) {
    const double stamp = 100.0 + 0.25 * frame;  // 4 Hz, an arbitrary start
    const float now = *clock.tick(stamp);
    ASSERT_TRUE(project_saliency(w.grid, w.scene, w.obs, c, now).ok());
    (void)apply_inhibition(w.grid, c, now);
    if (w.grid.state(poster) == VoxelState::kOccupiedInhibited && inhibited_s < 0)
      inhibited_s = now;
  }
  EXPECT_GT(inhibited_s, predicted_s);
  EXPECT_LE(inhibited_s, predicted_s + kFramePeriod_s);
  EXPECT_FALSE(clock.tick(50.0).has_value());  // time going backwards
  EXPECT_FALSE(clock.tick(std::nan("")).has_value());
  EXPECT_EQ(clock.frames(), 80u);
}

TEST(SaliencyMapping, SalientVoxelTurningFreeLeavesTheSalientSetAndKeepsItsClock) {
  PosterWall w;
  const SaliencyMappingConfig c = poster_config();
  ASSERT_TRUE(project_saliency(w.grid, w.scene, w.obs, c, 0.0f).ok());
  const std::size_t salient = w.grid.salient_voxels().size();
  const VoxelKey k{15, 9, 6};
  ASSERT_EQ(w.grid.state(k), VoxelState::kOccupiedSalient);
  const uint32_t b = *w.grid.block_index(block_of(k));
  w.grid.set_log_odds(b, local_index(k), w.grid.log_odds_min());  // occupancy dropped
  w.scene.update(w.grid, std::vector<uint32_t>{b});
  const InhibitionResult r = apply_inhibition(w.grid, c, 1.0f);
  EXPECT_EQ(r.freed, 1u);
  EXPECT_EQ(w.grid.salient_voxels().size(), salient - 1);
  EXPECT_EQ(w.grid.state(k), VoxelState::kFree);
  // Occupied again at frame 950, past the inhibition age: salient again with the frame-0
  // stamp, and inhibited by the same frame's IOR pass.
  w.grid.set_log_odds(b, local_index(k), w.grid.log_odds_max());
  w.scene.update(w.grid, std::vector<uint32_t>{b});
  ASSERT_TRUE(project_saliency(w.grid, w.scene, w.obs, c, 950.0f).ok());
  EXPECT_EQ(w.grid.state(k), VoxelState::kOccupiedSalient);
  EXPECT_EQ(w.grid.find_block(block_of(k))->salient_since[static_cast<std::size_t>(local_index(k))],
            0.0f);
  (void)apply_inhibition(w.grid, c, 950.0f);
  EXPECT_EQ(w.grid.state(k), VoxelState::kOccupiedInhibited);
}

// ---- determinism ----------------------------------------------------------------------

/// Several frames of a synthetic saliency pattern onto the integrated room, with IOR.
VoxelGrid run_room(int threads, double spill_radius_px = 0.0) {
  VoxelGrid grid = [] {
    const test::BoxWorld w = test::furnished_room();
    VoxelGrid g(test::room_grid_config(w, 0.2));
    (void)test::integrate_frames(g, w, test::paper_camera(0.125), test::survey_poses(w, 3, 8));
    return g;
  }();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    MapScene scene;
    scene.build(grid);
    const auto poses = test::survey_poses(test::furnished_room(), 2, 6);
    SaliencyMappingConfig c;
    c.beta = 0.2;  // inhibit within the run
    c.spill_radius_px = spill_radius_px;
    SaliencyObservation obs;
    obs.K = test::paper_camera(0.25);
    obs.render_scale = 0.25;
    obs.saliency = cv::Mat(obs.K.height, obs.K.width, CV_8UC1);
    for (int v = 0; v < obs.K.height; ++v)
      for (int u = 0; u < obs.K.width; ++u)
        obs.saliency.at<uint8_t>(v, u) =
            static_cast<uint8_t>(((u / 16) * 37 + (v / 12) * 91) % 256);
    for (std::size_t f = 0; f < poses.size(); ++f) {
      obs.T_W_C = poses[f];
      const auto now = static_cast<float>(f);
      ASSERT_TRUE(project_saliency(grid, scene, obs, c, now).ok());
      (void)apply_inhibition(grid, c, now);
    }
  });
  return grid;
}

class SaliencyMappingThreads : public ::testing::TestWithParam<double> {};

TEST_P(SaliencyMappingThreads, BitIdenticalForOneAndTwoThreads) {
  const VoxelGrid a = run_room(1, GetParam()), b = run_room(2, GetParam());
  ASSERT_EQ(a.num_blocks(), b.num_blocks());
  std::size_t salient = 0, inhibited = 0, observed = 0;
  for (uint32_t i = 0; i < a.num_blocks(); ++i) {
    const VoxelBlock &x = a.block(i), &y = b.block(i);
    ASSERT_EQ(a.block_key(i), b.block_key(i));
    EXPECT_EQ(std::memcmp(x.saliency.data(), y.saliency.data(), sizeof(x.saliency)), 0) << i;
    EXPECT_EQ(
        std::memcmp(x.saliency_state.data(), y.saliency_state.data(), sizeof(x.saliency_state)), 0);
    EXPECT_EQ(std::memcmp(x.salient_since.data(), y.salient_since.data(), sizeof(x.salient_since)),
              0);
    EXPECT_EQ(std::memcmp(x.observations.data(), y.observations.data(), sizeof(x.observations)), 0);
    for (int v = 0; v < kBlockVoxels; ++v)
      observed += x.observations[static_cast<std::size_t>(v)] > 0 ? 1 : 0;
  }
  EXPECT_EQ(a.salient_voxels(), b.salient_voxels());
  salient = a.counts_in_bounds().salient;
  inhibited = a.counts_in_bounds().inhibited;
  std::printf("observed %zu voxels, salient %zu, inhibited %zu\n", observed, salient, inhibited);
  EXPECT_GT(observed, 1000u);
  EXPECT_GT(salient, 0u);
  EXPECT_GT(inhibited, 0u);
}

// Without and with the spill rule (its median pass runs rows in parallel).
INSTANTIATE_TEST_SUITE_P(Spill, SaliencyMappingThreads, ::testing::Values(0.0, 32.0));

}  // namespace
}  // namespace vsep
