// The perception pipeline on simulated frames: saliency lands on the salient object, bad
// frames change nothing, results do not depend on the thread count.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>
#include <string_view>

#include "support/sim_frames.hpp"
#include "support/test_paths.hpp"
#include "vsep/engine/perception.hpp"
#include "vsep/io/map_file.hpp"

namespace vsep {
namespace {

// The recorded frames explore at least this fraction of the map (a floor, not a target).
constexpr double kMinExploredFraction = 0.5;
// At least this fraction of the painting's surface voxels are labelled salient.
constexpr double kMinSalientPaintingFraction = 0.5;

PerceptionConfig config_for(const sim::World& world) {
  PerceptionConfig c;
  c.map.bounds = world.bounds();
  c.map.resolution_m = 0.2;
  return c;
}

// e_x: one salient painting on the east wall. The robot turns on the spot at the start and
// then looks at the painting from the middle of the room.
class PerceptionEx : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim_ = new test::SimSetup(test::load_sim(test::data_path("scenes/e_x.yaml")));
    const State4 start = sim_->world->start();
    std::vector<State4> path = test::turn_on_the_spot(start);
    path.push_back({Vec3d(3.0, 2.5, 1.2), 0.2});
    path.push_back({Vec3d(3.5, 3.0, 1.2), 0.0});
    frames_ = new std::vector<CameraFrame>(test::fly(*sim_, start, path));
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete sim_;
  }
  static test::SimSetup* sim_;
  static std::vector<CameraFrame>* frames_;
};
test::SimSetup* PerceptionEx::sim_ = nullptr;
std::vector<CameraFrame>* PerceptionEx::frames_ = nullptr;

TEST_F(PerceptionEx, ThePaintingIsFarMoreSalientThanTheRestOfTheRoom) {
  // The model keeps the top ~5 % of every frame, so some wall and furniture voxels get
  // labelled salient too (as in the paper's maps); the painting must stand out clearly.
  Perception p(config_for(*sim_->world));
  for (const CameraFrame& f : *frames_)
    ASSERT_TRUE(p.integrate(f).ok());
  const VoxelGrid& g = p.map();
  // Ground truth: the voxels holding the painting's surface points seen in the frames
  // (pixels whose object id is the painting, back-projected with their depth).
  const uint32_t painting_id = sim_->world->salient_objects().at(0);
  std::set<VoxelKey> painting;
  for (const CameraFrame& f : *frames_) {
    const RenderedView v = sim_->camera->render(f.T_W_C, /*with_object_ids=*/true);
    for (int r = 0; r < f.K.height; ++r)
      for (int c = 0; c < f.K.width; ++c)
        if (v.object_ids.at<int32_t>(r, c) == static_cast<int32_t>(painting_id))
          painting.insert(g.key_of(f.T_W_C * (f.K.unproject(c, r) * v.depth_m.at<float>(r, c))));
  }
  std::size_t on = painting.size(), on_salient = 0, off = 0, off_salient = 0;
  g.for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    const bool labelled = s == VoxelState::kOccupiedSalient || s == VoxelState::kOccupiedInhibited;
    if (painting.count(k) != 0) {
      on_salient += labelled ? 1 : 0;
    } else if (is_occupied(s)) {
      ++off;
      off_salient += labelled ? 1 : 0;
    }
  });
  const double on_fraction =
      static_cast<double>(on_salient) / static_cast<double>(std::max<std::size_t>(on, 1));
  const double off_fraction =
      static_cast<double>(off_salient) / static_cast<double>(std::max<std::size_t>(off, 1));
  std::printf(
      "frames %zu, explored %.3f; painting: %zu of its %zu surface voxels salient (%.2f); "
      "elsewhere: %zu of %zu (%.3f)\n",
      frames_->size(), g.explored_fraction(), on_salient, on, on_fraction, off_salient, off,
      off_fraction);
  EXPECT_GT(g.explored_fraction(), kMinExploredFraction);
  constexpr double kMinPaintingSalient = 0.5;  // at least half of the painting's voxels
  constexpr double kMinContrast = 5.0;         // and 5x the rate of the rest of the room
  ASSERT_GT(on, 10u);
  EXPECT_GE(on_fraction, kMinPaintingSalient);
  EXPECT_GE(on_fraction, kMinContrast * off_fraction);
}

// The ground-truth ablation (sim::SaliencySource::kSceneLabels): the camera supplies the
// scene's labels as the saliency image and the pipeline uses them instead of the model, so
// the painting is labelled and nothing away from it is.
TEST_F(PerceptionEx, SuppliedSceneLabelSaliencyLabelsOnlyThePainting) {
  test::SimSetup sim = test::load_sim(test::data_path("scenes/e_x.yaml"));
  sim::CameraConfig cc = sim.camera->config();
  cc.saliency_source = sim::SaliencySource::kSceneLabels;
  sim.camera = std::make_unique<sim::SimCamera>(*sim.world, cc);
  const State4 start = sim.world->start();
  std::vector<State4> path = test::turn_on_the_spot(start);
  path.push_back({Vec3d(3.0, 2.5, 1.2), 0.2});
  path.push_back({Vec3d(3.5, 3.0, 1.2), 0.0});
  const std::vector<CameraFrame> frames = test::fly(sim, start, path);
  Perception p(config_for(*sim.world));
  const uint32_t painting_id = sim.world->salient_objects().at(0);
  std::set<VoxelKey> painting;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const CameraFrame& f = frames[i];
    ASSERT_EQ(f.saliency.type(), CV_8UC1);
    ASSERT_EQ(f.saliency.size(), f.bgr.size());
    const RenderedView v = sim.camera->render(f.T_W_C, /*with_object_ids=*/true);
    for (int r = 0; r < f.K.height; ++r)
      for (int c = 0; c < f.K.width; ++c) {
        const bool on = v.object_ids.at<int32_t>(r, c) == static_cast<int32_t>(painting_id);
        ASSERT_EQ(f.saliency.at<uint8_t>(r, c), on ? 255 : 0) << "pixel " << c << ", " << r;
        if (on)
          painting.insert(
              p.map().key_of(f.T_W_C * (f.K.unproject(c, r) * v.depth_m.at<float>(r, c))));
      }
    ASSERT_TRUE(p.integrate(f).ok());
    EXPECT_EQ(cv::countNonZero(p.last_saliency() != f.saliency), 0);  // used as supplied
  }
  auto near_painting = [&](const VoxelKey& k) {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          if (painting.count({k.x + dx, k.y + dy, k.z + dz}) != 0) return true;
    return false;
  };
  std::size_t on_salient = 0, labelled = 0, away = 0;
  p.map().for_each_known_voxel([&](const VoxelKey& k, VoxelState s) {
    if (s != VoxelState::kOccupiedSalient && s != VoxelState::kOccupiedInhibited) return;
    ++labelled;
    on_salient += painting.count(k);
    away += near_painting(k) ? 0 : 1;
  });
  std::printf("painting: %zu of its %zu surface voxels salient; %zu labelled, %zu away from it\n",
              on_salient, painting.size(), labelled, away);
  ASSERT_GT(painting.size(), 10u);
  EXPECT_GE(static_cast<double>(on_salient),
            kMinSalientPaintingFraction * static_cast<double>(painting.size()));
  EXPECT_EQ(away, 0u);  // no voxel more than one voxel from the painting
}

TEST_F(PerceptionEx, RejectedFramesChangeNothing) {
  Perception p(config_for(*sim_->world));
  for (std::size_t i = 0; i < 8; ++i)
    ASSERT_TRUE(p.integrate((*frames_)[i]).ok());
  const std::vector<uint8_t> before = io::encode_map(p.map());
  const uint64_t frames_before = p.frames();

  CameraFrame f = (*frames_)[8];
  auto expect_rejected = [&](const CameraFrame& bad, FrameStatus status) {
    const FrameResult r = p.integrate(bad);
    EXPECT_EQ(r.status, status) << r.message;
    EXPECT_FALSE(r.message.empty());
    EXPECT_FALSE(r.map_changed);
    EXPECT_EQ(io::encode_map(p.map()), before);
    EXPECT_EQ(p.frames(), frames_before);
  };
  CameraFrame bad = f;
  bad.T_W_C.translation().x() = NAN;
  expect_rejected(bad, FrameStatus::kInvalidPose);
  bad = f;
  bad.stamp_s = (*frames_)[7].stamp_s;  // not later than the previous frame
  expect_rejected(bad, FrameStatus::kInvalidStamp);
  bad.stamp_s = (*frames_)[2].stamp_s;  // backwards
  expect_rejected(bad, FrameStatus::kInvalidStamp);
  bad.stamp_s = INFINITY;
  expect_rejected(bad, FrameStatus::kInvalidStamp);
  bad = f;
  bad.K.fx = 0.0;
  expect_rejected(bad, FrameStatus::kInvalidIntrinsics);
  // Found by fuzzing: rays the ray caster (floats, Embree) cannot cast made Embree assert.
  bad = f;
  bad.K.fx = 1e-300;  // positive and finite, but every ray off the axis is infinite
  expect_rejected(bad, FrameStatus::kInvalidIntrinsics);
  bad = f;
  bad.T_W_C.translation().x() = 1e30;  // finite in double, infinite as a float
  expect_rejected(bad, FrameStatus::kInvalidPose);
  bad = f;
  bad.depth_m = cv::Mat(f.depth_m.size(), CV_16UC1, cv::Scalar(1000));
  expect_rejected(bad, FrameStatus::kInvalidImage);
  bad = f;
  cv::cvtColor(f.bgr, bad.bgr, cv::COLOR_BGR2GRAY);
  expect_rejected(bad, FrameStatus::kInvalidImage);
  bad = f;
  bad.bgr = f.bgr(cv::Rect(0, 0, 100, 100));
  expect_rejected(bad, FrameStatus::kInvalidImage);
  bad = f;  // a supplied saliency image of the wrong type, then of the wrong size
  bad.saliency = cv::Mat(f.bgr.size(), CV_32FC1, cv::Scalar(1.0f));
  expect_rejected(bad, FrameStatus::kInvalidImage);
  bad.saliency = cv::Mat(100, 100, CV_8UC1, cv::Scalar(255));
  expect_rejected(bad, FrameStatus::kInvalidImage);
  // The good frame is still accepted afterwards.
  const FrameResult good = p.integrate(f);
  EXPECT_TRUE(good.ok());
  EXPECT_TRUE(good.map_changed);
  EXPECT_NE(io::encode_map(p.map()), before);
}

// A step that fails after the depth was applied (simulated by PerceptionTestAccess's hook
// throwing, as an allocation or an Embree error would) must be reported, not thrown: the map
// has changed, and Engine::integrate counts a new map version on map_changed. A failed scene
// update leaves the scene behind the grid; the next frame must rebuild it, so that its
// projection finds the voxels the failed frame added.
TEST_F(PerceptionEx, AStepFailingAfterIntegrationIsReportedAndTheSceneRecovers) {
  ASSERT_GE(frames_->size(), 14u);
  auto fail_at = [](std::string_view target) {
    return [target](std::string_view step) {
      if (step == target) throw std::runtime_error("injected failure");
    };
  };
  // p: the scene update of frame 8 fails. q: frame 8's projection fails instead, so both
  // skip frame 8's projection, and from frame 9 on they must label the map identically.
  Perception p(config_for(*sim_->world)), q(config_for(*sim_->world));
  for (std::size_t i = 0; i < 8; ++i) {
    ASSERT_TRUE(p.integrate((*frames_)[i]).ok());
    ASSERT_TRUE(q.integrate((*frames_)[i]).ok());
  }
  const std::vector<uint8_t> before = io::encode_map(p.map());
  PerceptionTestAccess::set_fault_hook(p, fail_at("scene"));
  PerceptionTestAccess::set_fault_hook(q, fail_at("projection"));
  const FrameResult rp = p.integrate((*frames_)[8]), rq = q.integrate((*frames_)[8]);
  for (const FrameResult* r : {&rp, &rq}) {
    EXPECT_EQ(r->status, FrameStatus::kInternalError);
    EXPECT_TRUE(r->map_changed);
    EXPECT_NE(r->message.find("injected failure"), std::string::npos) << r->message;
    EXPECT_NE(r->message.find("occupancy was updated"), std::string::npos) << r->message;
  }
  EXPECT_NE(rp.message.find("map scene update"), std::string::npos) << rp.message;
  EXPECT_NE(rq.message.find("saliency projection"), std::string::npos) << rq.message;
  EXPECT_FALSE(p.scene_current());
  EXPECT_TRUE(q.scene_current());
  EXPECT_NE(io::encode_map(p.map()), before);  // the depth was applied
  EXPECT_EQ(p.frames(), 9u);                   // and the frame counted by the IOR clock
  EXPECT_EQ(io::encode_map(p.map()), io::encode_map(q.map()));
  auto occupied_in_a_fresh_scene = [&] {
    MapScene fresh(p.config().scene);
    fresh.build(p.map());
    return fresh.stats().occupied_voxels;
  };
  ASSERT_NE(p.scene().stats().occupied_voxels, occupied_in_a_fresh_scene());  // behind the grid
  PerceptionTestAccess::set_fault_hook(p, {});
  PerceptionTestAccess::set_fault_hook(q, {});
  // A frame without returns changes no block, so only the rebuild can bring the scene up to
  // date.
  CameraFrame blank = (*frames_)[9];
  blank.stamp_s = 0.5 * ((*frames_)[8].stamp_s + (*frames_)[9].stamp_s);
  blank.depth_m = cv::Mat(blank.depth_m.size(), CV_32FC1, cv::Scalar(0.0f));
  ASSERT_TRUE(p.integrate(blank).ok());
  ASSERT_TRUE(q.integrate(blank).ok());
  EXPECT_TRUE(p.scene_current());
  EXPECT_EQ(p.scene().stats().occupied_voxels, occupied_in_a_fresh_scene());
  std::size_t salient_after = 0;
  for (std::size_t i = 9; i < 14; ++i) {
    const FrameResult a = p.integrate((*frames_)[i]), b = q.integrate((*frames_)[i]);
    ASSERT_TRUE(a.ok()) << a.message;
    ASSERT_TRUE(b.ok()) << b.message;
    EXPECT_TRUE(p.scene_current());
    EXPECT_EQ(a.projection.rays_hit, b.projection.rays_hit) << "frame " << i;
    EXPECT_EQ(a.projection.voxels_observed, b.projection.voxels_observed) << "frame " << i;
    salient_after = a.salient_voxels;
  }
  EXPECT_EQ(io::encode_map(p.map()), io::encode_map(q.map()));
  EXPECT_GT(salient_after, 0u);

  // reset_map whose scene build fails: the exception propagates, the map is kept, and the
  // scene (which a real failure leaves part-built) is rebuilt with the next frame.
  const std::vector<uint8_t> kept_map = io::encode_map(p.map());
  PerceptionTestAccess::set_fault_hook(p, fail_at("scene"));
  EXPECT_THROW(p.reset_map(VoxelGrid(p.config().map), p.clock_state()), std::runtime_error);
  PerceptionTestAccess::set_fault_hook(p, {});
  EXPECT_EQ(io::encode_map(p.map()), kept_map);
  EXPECT_FALSE(p.scene_current());
  blank.stamp_s = (*frames_)[13].stamp_s + 0.01;
  ASSERT_TRUE(p.integrate(blank).ok());
  EXPECT_TRUE(p.scene_current());
  EXPECT_EQ(p.scene().stats().occupied_voxels, occupied_in_a_fresh_scene());

  // The saliency model and inhibition: reported the same way. A failure in integration
  // itself changes nothing (integration applies atomically) and propagates.
  Perception m(config_for(*sim_->world));
  ASSERT_TRUE(m.integrate((*frames_)[0]).ok());
  PerceptionTestAccess::set_fault_hook(m, fail_at("model"));
  FrameResult r = m.integrate((*frames_)[1]);
  EXPECT_EQ(r.status, FrameStatus::kInternalError);
  EXPECT_TRUE(r.map_changed);
  EXPECT_NE(r.message.find("saliency model: injected failure"), std::string::npos) << r.message;
  EXPECT_TRUE(m.last_saliency().empty());
  PerceptionTestAccess::set_fault_hook(m, fail_at("inhibition"));
  r = m.integrate((*frames_)[2]);
  EXPECT_EQ(r.status, FrameStatus::kInternalError);
  EXPECT_TRUE(r.map_changed);
  EXPECT_NE(r.message.find("inhibition of return: injected failure"), std::string::npos)
      << r.message;
  EXPECT_FALSE(m.last_saliency().empty());  // this frame's model ran
  PerceptionTestAccess::set_fault_hook(m, fail_at("integration"));
  const std::vector<uint8_t> kept = io::encode_map(m.map());
  const uint64_t frames_kept = m.frames();
  EXPECT_THROW((void)m.integrate((*frames_)[3]), std::runtime_error);
  EXPECT_EQ(io::encode_map(m.map()), kept);
  EXPECT_EQ(m.frames(), frames_kept);
  PerceptionTestAccess::set_fault_hook(m, {});
  EXPECT_TRUE(m.integrate((*frames_)[3]).ok());
}

TEST_F(PerceptionEx, ResumingFromAStoredMapAndClockEqualsRunningOn) {
  // A mission continued from a stored map (and the clock that stamped it) must label the
  // map exactly as the uninterrupted mission does.
  constexpr std::size_t kSplit = 10, kEnd = 16;
  ASSERT_GE(frames_->size(), kEnd);
  Perception whole(config_for(*sim_->world));
  for (std::size_t i = 0; i < kSplit; ++i)
    ASSERT_TRUE(whole.integrate((*frames_)[i]).ok());
  const VoxelGrid stored = io::decode_map(io::encode_map(whole.map()), "stored");
  const IorClockState clock = whole.clock_state();
  EXPECT_EQ(clock.frames, kSplit);
  for (std::size_t i = kSplit; i < kEnd; ++i)
    ASSERT_TRUE(whole.integrate((*frames_)[i]).ok());

  Perception resumed(config_for(*sim_->world));
  resumed.reset_map(stored, clock);
  EXPECT_EQ(resumed.frames(), kSplit);
  const FrameResult old = resumed.integrate((*frames_)[kSplit - 1]);  // not later than the clock
  EXPECT_EQ(old.status, FrameStatus::kInvalidStamp) << old.message;
  for (std::size_t i = kSplit; i < kEnd; ++i)
    ASSERT_TRUE(resumed.integrate((*frames_)[i]).ok());
  EXPECT_TRUE(io::encode_map(resumed.map()) == io::encode_map(whole.map()));
  EXPECT_EQ(resumed.clock_state(), whole.clock_state());

  // A map of another resolution or other bounds, or a bad clock, is refused unchanged.
  PerceptionConfig other = config_for(*sim_->world);
  other.map.resolution_m = 0.1;
  EXPECT_THROW(resumed.reset_map(VoxelGrid(other.map), clock), std::invalid_argument);
  IorClockState bad = clock;
  bad.last_stamp_s = bad.first_stamp_s - 1.0;
  EXPECT_THROW(resumed.reset_map(stored, bad), std::invalid_argument);
  EXPECT_EQ(resumed.clock_state(), whole.clock_state());
}

TEST_F(PerceptionEx, MapIsBitIdenticalForOneAndTwoThreads) {
  auto run = [&](int threads) {
    tbb::task_arena arena(threads);
    return arena.execute([&] {
      Perception p(config_for(*sim_->world));
      for (const CameraFrame& f : *frames_)
        EXPECT_TRUE(p.integrate(f).ok());
      return io::encode_map(p.map());
    });
  };
  const std::vector<uint8_t> one = run(1), two = run(2);
  EXPECT_EQ(one.size(), two.size());
  EXPECT_TRUE(one == two);
}

}  // namespace
}  // namespace vsep
