// MapScene against the DDA reference: first hits, occlusion, update vs fresh build.

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "support/map_scene_backends.hpp"
#include "support/mapping_scenes.hpp"
#include "vsep/kernels/dda.hpp"
#include "vsep/kernels/grid_accessor.hpp"
#include "vsep/kernels/map_scene.hpp"

namespace vsep {
namespace {

// Two answers that differ are a tie when both voxels are entered within this distance
// (single-precision Embree against the double-precision DDA).
constexpr double kTieToleranceM = 1e-4;
constexpr double kMinAgreement = 0.999;  // issue #5
constexpr int kRandomRays = 20000;

struct Tally {
  int rays = 0, agree = 0, ties = 0, grazes = 0, unexplained = 0;
  double max_distance_error = 0.0;  // on agreeing hits
  [[nodiscard]] double agreement() const { return rays == 0 ? 1.0 : double(agree) / rays; }
};

/// True when the segment [0, t_max] meets the interior of voxel k's box, shrunk by the
/// tolerance on every side.
bool enters_interior(const VoxelGrid& grid, const VoxelKey& k, const Vec3d& o, const Vec3d& d,
                     double t_max) {
  const double r = grid.resolution();
  double t_in = 0.0, t_out = t_max;
  for (int a = 0; a < 3; ++a) {
    const double lo = (&k.x)[a] * r + kTieToleranceM, hi = (&k.x)[a] * r + r - kTieToleranceM;
    if (d[a] == 0.0) {
      if (o[a] <= lo || o[a] >= hi) return false;
      continue;
    }
    double t0 = (lo - o[a]) / d[a], t1 = (hi - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::max(t_in, t0);
    t_out = std::min(t_out, t1);
  }
  return t_in < t_out;
}

/// A difference is explained when the earlier answer is a voxel the ray only touches (an
/// edge, a corner, a face it runs along or starts on, the very end of the segment): the
/// segment never enters the voxel's interior, so which touching voxel is "first" is a tie.
bool grazes(const VoxelGrid& grid, const std::optional<MapHit>& a, const std::optional<MapHit>& b,
            const Vec3d& o, const Vec3d& d, double t_max) {
  const std::optional<MapHit>& earlier = !b || (a && a->distance_m <= b->distance_m) ? a : b;
  return earlier && !enters_interior(grid, earlier->key, o, d, t_max);
}

void compare(const VoxelGrid& grid, const MapScene& scene, const std::vector<MapRay>& rays,
             Tally& tally, bool print_first = true) {
  std::vector<std::optional<MapHit>> hits(rays.size());
  scene.first_hits(rays, hits);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Vec3d o = rays[i].origin_W.cast<double>(), d = rays[i].dir_W.cast<double>();
    const double t_max = rays[i].t_max_m;
    const auto ref = test::dda_first_hit(grid, o, d, t_max);
    const auto& got = hits[i];
    ++tally.rays;
    if (ref.has_value() == got.has_value() && (!ref || ref->key == got->key)) {
      ++tally.agree;
      if (ref)
        tally.max_distance_error =
            std::max(tally.max_distance_error, std::abs(double(ref->distance_m) - got->distance_m));
      continue;
    }
    if (ref && got && std::abs(double(ref->distance_m) - got->distance_m) < kTieToleranceM) {
      ++tally.ties;
      continue;
    }
    if (grazes(grid, got, ref, o, d, t_max)) {
      ++tally.grazes;
      continue;
    }
    ++tally.unexplained;
    if (print_first && tally.unexplained <= 5) {
      std::printf("  unexplained: o=(%.9g %.9g %.9g) d=(%.9g %.9g %.9g) t_max=%.9g ref=%s got=%s\n",
                  o.x(), o.y(), o.z(), d.x(), d.y(), d.z(), t_max,
                  ref ? (std::to_string(ref->key.x) + "," + std::to_string(ref->key.y) + "," +
                         std::to_string(ref->key.z) + "@" + std::to_string(ref->distance_m))
                            .c_str()
                      : "miss",
                  got ? (std::to_string(got->key.x) + "," + std::to_string(got->key.y) + "," +
                         std::to_string(got->key.z) + "@" + std::to_string(got->distance_m))
                            .c_str()
                      : "miss");
    }
  }
}

/// Random rays from non-occupied voxels inside the extent.
std::vector<MapRay> random_rays(const VoxelGrid& grid, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  const Aabb e = grid.extent();
  std::uniform_real_distribution<double> ux(e.min.x(), e.max.x()), uy(e.min.y(), e.max.y()),
      uz(e.min.z(), e.max.z()), ut(0.5, 9.0);
  std::normal_distribution<double> g;
  std::vector<MapRay> rays;
  while (static_cast<int>(rays.size()) < n) {
    const Vec3f o = Vec3d(ux(rng), uy(rng), uz(rng)).cast<float>();
    if (is_occupied(grid.state(o.cast<double>()))) continue;
    const Vec3f d = Vec3d(g(rng), g(rng), g(rng)).normalized().cast<float>();
    rays.push_back({o, d, static_cast<float>(ut(rng))});
  }
  return rays;
}

/// Rays that start on voxel face planes and run along them or along axes.
std::vector<MapRay> face_rays(const VoxelGrid& grid, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  const double r = grid.resolution();
  const VoxelKey lo = grid.extent_min_key(), hi = grid.extent_max_key();
  std::uniform_int_distribution<int> kx(lo.x + 1, hi.x), ky(lo.y + 1, hi.y), kz(lo.z + 1, hi.z),
      kind(0, 3);
  std::uniform_real_distribution<double> frac(0.0, 1.0), ut(0.5, 9.0);
  std::normal_distribution<double> g;
  std::vector<MapRay> rays;
  while (static_cast<int>(rays.size()) < n) {
    // Each coordinate either exactly on a plane or inside a voxel.
    Vec3d o((kx(rng) + (frac(rng) < 0.5 ? 0.0 : frac(rng))) * r,
            (ky(rng) + (frac(rng) < 0.5 ? 0.0 : frac(rng))) * r,
            (kz(rng) + (frac(rng) < 0.5 ? 0.0 : frac(rng))) * r);
    if (is_occupied(grid.state(o))) continue;
    Vec3d d(g(rng), g(rng), g(rng));
    switch (kind(rng)) {
      case 0:
        d = Vec3d::Zero();
        d[rng() % 3] = frac(rng) < 0.5 ? -1.0 : 1.0;
        break;  // along an axis
      case 1:
        d[rng() % 3] = 0.0;
        break;  // in a plane
      case 2:
        d = Vec3d(1.0, frac(rng) < 0.5 ? 1.0 : -1.0, 0.0);
        break;  // diagonal: edges
      default:
        d = Vec3d(1.0, 1.0, frac(rng) < 0.5 ? 1.0 : -1.0);
        break;  // corners
    }
    rays.push_back({o.cast<float>(), d.normalized().cast<float>(), static_cast<float>(ut(rng))});
  }
  return rays;
}

/// Thin walls (one voxel), an L corner, a 1-voxel pillar, scattered voxels, a closed box.
VoxelGrid synthetic_map() {
  GridConfig c;
  c.resolution_m = 0.2;
  c.bounds = {Vec3d(-2, -2, -1), Vec3d(5, 4, 2)};
  c.margin_m = 0.4;
  VoxelGrid g(c);
  test::set_occupied_box(g, {3, -10, -5}, {3, 19, 9});    // thin wall x = 0.6 m, across blocks
  test::set_occupied_box(g, {8, 7, -5}, {20, 7, 9});      // thin wall y = 1.4 m
  test::set_occupied_box(g, {8, 7, -5}, {8, 15, 9});      // ... an L corner with it
  test::set_occupied_box(g, {15, 15, -5}, {15, 15, 9});   // a 1-voxel pillar on a block edge
  test::set_occupied_box(g, {-8, -8, -5}, {22, 18, -5});  // floor
  test::set_occupied_box(g, {-4, 10, 0}, {-1, 13, 3});    // a solid box
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> x(-10, 24), y(-10, 19), z(-5, 9);
  for (int i = 0; i < 300; ++i)
    test::set_occupied(g, {x(rng), y(rng), z(rng)});
  return g;
}

VoxelGrid room_map() {
  const test::BoxWorld w = test::furnished_room();
  VoxelGrid g(test::room_grid_config(w, 0.2));
  (void)test::integrate_frames(g, w, test::paper_camera(0.125), test::survey_poses(w, 3, 8));
  return g;
}

class MapSceneOracle : public ::testing::TestWithParam<MapSceneRepresentation> {
 protected:
  MapScene make_scene(bool cull = true) const { return make_map_scene(GetParam(), {}, cull); }
};

void report(const char* what, const Tally& t) {
  std::printf("[%s] rays %d agree %d (%.4f %%) ties %d grazes %d unexplained %d max |dt| %.2e m\n",
              what, t.rays, t.agree, 100.0 * t.agreement(), t.ties, t.grazes, t.unexplained,
              t.max_distance_error);
}

TEST_P(MapSceneOracle, FirstHitMatchesDdaOnSyntheticMap) {
  const VoxelGrid g = synthetic_map();
  MapScene scene = make_scene();
  scene.build(g);
  Tally random, faces;
  compare(g, scene, random_rays(g, kRandomRays, 1), random);
  compare(g, scene, face_rays(g, kRandomRays / 2, 2), faces);
  report((std::string(to_string(GetParam())) + " synthetic random").c_str(), random);
  report((std::string(to_string(GetParam())) + " synthetic faces").c_str(), faces);
  EXPECT_GE(random.agreement(), kMinAgreement);
  EXPECT_EQ(random.unexplained, 0);
  EXPECT_EQ(faces.unexplained, 0);
  EXPECT_LT(random.max_distance_error, kTieToleranceM);
}

TEST_P(MapSceneOracle, FirstHitMatchesDdaOnIntegratedRoom) {
  const VoxelGrid g = room_map();
  ASSERT_GT(g.counts_in_bounds().occupied, 1000u);
  MapScene scene = make_scene();
  scene.build(g);
  EXPECT_EQ(scene.stats().occupied_voxels, [&] {
    std::size_t n = 0;
    g.for_each_known_voxel([&](const VoxelKey&, VoxelState s) { n += is_occupied(s) ? 1 : 0; });
    return n;
  }());
  Tally random, faces;
  compare(g, scene, random_rays(g, kRandomRays, 3), random);
  compare(g, scene, face_rays(g, kRandomRays / 2, 4), faces);
  report((std::string(to_string(GetParam())) + " room random").c_str(), random);
  report((std::string(to_string(GetParam())) + " room faces").c_str(), faces);
  EXPECT_GE(random.agreement(), kMinAgreement);
  EXPECT_EQ(random.unexplained, 0);
  EXPECT_EQ(faces.unexplained, 0);
}

TEST_P(MapSceneOracle, UpdateAfterFramesEqualsFreshBuild) {
  const test::BoxWorld w = test::furnished_room();
  VoxelGrid g(test::room_grid_config(w, 0.2));
  const auto K = test::paper_camera(0.125);
  const auto poses = test::survey_poses(w, 3, 8);
  MapScene updated = make_scene();
  updated.build(g);  // empty
  for (const Pose& T : poses) {
    const auto changed = test::integrate_frames(g, w, K, {T});
    updated.update(g, changed);
  }
  // Remove and add voxels on block boundaries directly: exercises neighbour rebuilds.
  std::vector<uint32_t> changed;
  for (int32_t y = 0; y < 30; ++y) {
    for (const VoxelKey k : {VoxelKey{7, y, 7}, VoxelKey{8, y, 8}, VoxelKey{24, y, 0}}) {
      const uint32_t b = g.get_or_allocate(block_of(k));
      g.set_log_odds(b, local_index(k), (y % 3 == 0) ? g.log_odds_min() : g.log_odds_max());
      changed.push_back(b);
    }
  }
  updated.update(g, changed);
  MapScene fresh = make_scene();
  fresh.build(g);
  EXPECT_EQ(updated.stats().occupied_voxels, fresh.stats().occupied_voxels);
  EXPECT_EQ(updated.stats().primitives, fresh.stats().primitives);
  const auto rays = random_rays(g, kRandomRays, 9);
  std::vector<std::optional<MapHit>> a(rays.size()), b(rays.size());
  updated.first_hits(rays, a);
  fresh.first_hits(rays, b);
  int same = 0;
  for (std::size_t i = 0; i < rays.size(); ++i)
    same += a[i] == b[i] ? 1 : 0;
  std::printf("[%s] update vs build: %d / %zu identical\n", to_string(GetParam()), same,
              rays.size());
  EXPECT_EQ(same, static_cast<int>(rays.size()));
  Tally t;
  compare(g, updated, rays, t);
  report((std::string(to_string(GetParam())) + " updated").c_str(), t);
  EXPECT_EQ(t.unexplained, 0);
}

TEST_P(MapSceneOracle, ParallelBatchEqualsSerial) {
  const VoxelGrid g = synthetic_map();
  MapScene scene = make_scene();
  scene.build(g);
  const auto rays = random_rays(g, 5000, 11);
  std::vector<std::optional<MapHit>> a(rays.size()), b(rays.size());
  scene.first_hits(rays, a);
  scene.first_hits_parallel(rays, b);
  EXPECT_EQ(a, b);
  for (std::size_t i = 0; i < 200; ++i)
    EXPECT_EQ(scene.first_hit(rays[i]), a[i]);
}

TEST_P(MapSceneOracle, OcclusionIgnoresTheTargetAndMatchesDda) {
  const VoxelGrid g = room_map();
  MapScene scene = make_scene();
  scene.build(g);
  std::vector<VoxelKey> occupied;
  g.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    if (is_occupied(s)) occupied.push_back(k);
  });
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> ux(0.5, 9.5), uy(0.5, 5.5), uz(0.3, 2.7);
  int n = 0, agree = 0, visible = 0;
  for (int v = 0; v < 20; ++v) {
    Vec3d from(ux(rng), uy(rng), uz(rng));
    if (is_occupied(g.state(from))) continue;
    from = from.cast<float>().cast<double>();
    std::vector<Vec3d> targets;
    for (int i = 0; i < 500; ++i)
      targets.push_back(g.center_of(occupied[rng() % occupied.size()]));
    std::vector<uint8_t> out(targets.size()), out_par(targets.size());
    scene.occluded(from, targets, out);
    scene.occluded_parallel(from, targets, out_par);
    EXPECT_EQ(out, out_par);
    for (std::size_t i = 0; i < targets.size(); ++i) {
      // Reference: an occupied voxel other than the target entered before the target.
      const VoxelKey target = g.key_of(targets[i]);
      const Vec3d d = (targets[i] - from).normalized();
      const double t_target = test::voxel_entry_distance(g, target, from, d);
      GridAccessor acc(g);
      bool ref = false;
      traverse(from, targets[i], g.inv_resolution(), [&](const VoxelKey& k) {
        if (k == target) return false;
        if (acc.is_occupied(k) &&
            test::voxel_entry_distance(g, k, from, d) < t_target - 1e-3 * g.resolution()) {
          ref = true;
          return false;
        }
        return true;
      });
      ++n;
      agree += (ref == (out[i] != 0)) ? 1 : 0;
      visible += ref ? 0 : 1;
      if (i < 20) {
        EXPECT_EQ(scene.occluded(from, targets[i]), out[i] != 0);
      }
    }
  }
  std::printf("[%s] occlusion: %d / %d agree (%.4f %%), %d visible\n", to_string(GetParam()), agree,
              n, 100.0 * agree / n, visible);
  EXPECT_GE(double(agree) / n, kMinAgreement);
  EXPECT_GT(visible, n / 20);  // the test is not vacuous
}

TEST_P(MapSceneOracle, EmptyAndUnbuiltScenesMiss) {
  MapScene scene = make_scene();
  EXPECT_FALSE(scene.first_hit(Vec3d(0, 0, 0), Vec3d(1, 0, 0), 10.0).has_value());
  EXPECT_FALSE(scene.occluded(Vec3d(0, 0, 0), Vec3d(1, 0, 0)));
  GridConfig c;
  c.bounds = {Vec3d(0, 0, 0), Vec3d(2, 2, 2)};
  VoxelGrid g(c);
  scene.build(g);
  EXPECT_FALSE(scene.first_hit(Vec3d(0.1, 0.1, 0.1), Vec3d(1, 1, 1), 10.0).has_value());
  EXPECT_FALSE(scene.occluded(Vec3d(0.1, 0.1, 0.1), Vec3d(1.5, 1.5, 1.5)));
  test::set_occupied(g, {5, 0, 0});
  scene.update(g, std::vector<uint32_t>{0});
  const auto h = scene.first_hit(Vec3d(0.1, 0.1, 0.1), Vec3d(1, 0, 0), 10.0);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->key, (VoxelKey{5, 0, 0}));
  EXPECT_NEAR(h->distance_m, 0.9, 1e-6);
  EXPECT_FALSE(scene.first_hit(Vec3d(0.1, 0.1, 0.1), Vec3d(1, 0, 0), 0.85).has_value());
  EXPECT_TRUE(scene.occluded(Vec3d(0.1, 0.1, 0.1), Vec3d(1.5, 0.1, 0.1)));
  EXPECT_FALSE(scene.occluded(Vec3d(0.1, 0.1, 0.1), Vec3d(1.1, 0.1, 0.1)));  // the target itself
  g.clear();
  scene.update(g, {});  // cleared grid: rebuilt, empty
  EXPECT_FALSE(scene.first_hit(Vec3d(0.1, 0.1, 0.1), Vec3d(1, 0, 0), 10.0).has_value());
}

INSTANTIATE_TEST_SUITE_P(Representations, MapSceneOracle,
                         ::testing::Values(MapSceneRepresentation::kBlockMasks,
                                           MapSceneRepresentation::kBrickMasks,
                                           MapSceneRepresentation::kBlockQuads,
                                           MapSceneRepresentation::kVoxelBoxes),
                         [](const ::testing::TestParamInfo<MapSceneRepresentation>& p) {
                           return std::string(to_string(p.param));
                         });

TEST(MapSceneQuads, NoCullingAcrossBlocksGivesTheSameHits) {
  const VoxelGrid g = synthetic_map();
  MapScene culled = make_map_scene(MapSceneRepresentation::kBlockQuads, {}, true);
  MapScene unculled = make_map_scene(MapSceneRepresentation::kBlockQuads, {}, false);
  culled.build(g);
  unculled.build(g);
  EXPECT_GT(unculled.stats().primitives, culled.stats().primitives);
  const auto rays = random_rays(g, 5000, 21);
  std::vector<std::optional<MapHit>> a(rays.size()), b(rays.size());
  culled.first_hits(rays, a);
  unculled.first_hits(rays, b);
  int same = 0;
  for (std::size_t i = 0; i < rays.size(); ++i)
    same += a[i] == b[i] ? 1 : 0;
  std::printf("culled vs unculled: %d / %zu identical\n", same, rays.size());
  EXPECT_GE(double(same) / double(rays.size()), kMinAgreement);
}

}  // namespace
}  // namespace vsep
