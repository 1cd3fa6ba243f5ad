#include "vsep/ros1/bag_recorder.hpp"

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <set>

#include "vsep/ros1/bag_io.hpp"
#include "vsep/ros1/messages.hpp"
#include "vsep/ros1/replay.hpp"

namespace vsep::ros1 {

struct BagRecorder::Impl {
  RecorderOptions o;
  std::filesystem::path partial;
  std::unique_ptr<BagWriter> bag;
  double pitch_down_rad = 0.0;
  bool saliency_labels = false;
  double next_map_s = 0.0;
  uint32_t seq = 0;
  std::set<uint64_t> frame_stamps_ns;  // world -> base_link written at a frame: exact, kept

  Header header(double t_s, const std::string& frame) {
    return {seq++, to_ns(t_s + o.stamp_offset_s), frame};
  }
  void body_tf(double t_s, const State4& s) {
    TransformMsg t;
    t.header = header(t_s, o.world_frame);
    t.child_frame_id = o.base_frame;
    t.translation = s.position;
    t.rotation = yaw_rotation(s.yaw_rad);
    bag->transforms("/tf", {t});
  }
};

BagRecorder::BagRecorder(const RecorderOptions& options, const MissionConfig& config,
                         const std::string& config_yaml, const Aabb& bounds)
    : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.o = options;
  r.pitch_down_rad = config.engine.camera.pitch_down_rad;
  r.saliency_labels = config.saliency_source == sim::SaliencySource::kSceneLabels;
  r.partial = options.file.string() + ".vsep-partial-" + std::to_string(::getpid());
  try {
    r.bag = std::make_unique<BagWriter>(r.partial.string());
  } catch (const BagError& e) {
    throw std::runtime_error("--record-bag " + options.file.string() + ": " + e.what());
  }
  try {  // a constructor that throws runs no destructor: remove the partial file here
    nlohmann::json j;
    j["format"] = kMissionFormat;
    j["config_yaml"] = config_yaml;
    j["bounds"] = {{"min", {bounds.min.x(), bounds.min.y(), bounds.min.z()}},
                   {"max", {bounds.max.x(), bounds.max.y(), bounds.max.z()}}};
    j["stamp_offset_s"] = options.stamp_offset_s;
    j["saliency_topic"] = r.saliency_labels ? "/vsep/saliency_labels" : "";
    j["frames"] = {{"world", options.world_frame},
                   {"base", options.base_frame},
                   {"camera", options.camera_frame}};
    r.bag->text(kMissionTopic, to_ns(options.stamp_offset_s), j.dump(2));
    TransformMsg mount;
    mount.header = r.header(0.0, options.base_frame);
    mount.child_frame_id = options.camera_frame;
    mount.rotation = camera_mount_rotation(r.pitch_down_rad);
    r.bag->transforms("/tf_static", {mount});
  } catch (...) {
    r.bag.reset();
    std::error_code ec;
    std::filesystem::remove(r.partial, ec);
    throw;
  }
}

BagRecorder::~BagRecorder() {
  if (impl_ && impl_->bag) {
    impl_->bag.reset();
    std::error_code ec;
    std::filesystem::remove(impl_->partial, ec);  // not finished: no bag
  }
}

MissionObserver BagRecorder::observer() {
  Impl* r = impl_.get();
  MissionObserver ob;
  ob.odometry_rate_hz = r->o.odometry_rate_hz;
  // An odometry tick at a frame's stamp is left out: the frame's own state (exact, the one the
  // frame was rendered from) is already there, and one sample per stamp is what TF keeps.
  ob.on_odometry = [r](double t, const State4& s) {
    if (r->frame_stamps_ns.count(to_ns(t + r->o.stamp_offset_s)) == 0) r->body_tf(t, s);
  };
  ob.on_frame = [r](const CameraFrame& f, const State4& body, const FrameResult&) {
    const Header h = r->header(f.stamp_s, r->o.camera_frame);
    r->frame_stamps_ns.insert(h.stamp_ns);
    r->body_tf(f.stamp_s, body);
    r->bag->image("/camera/depth/image_raw", image(f.depth_m, h));
    r->bag->image("/camera/color/image_raw", image(f.bgr, h));
    const CameraInfoMsg ci = camera_info(f.K, h);
    r->bag->camera_info("/camera/depth/camera_info", ci);
    r->bag->camera_info("/camera/color/camera_info", ci);
    if (r->saliency_labels && !f.saliency.empty())
      r->bag->image("/vsep/saliency_labels", image(f.saliency, h));
  };
  ob.on_iteration = [r](const IterationRecord& it, const Engine& engine) {
    const Header h = r->header(it.stamp_s, r->o.world_frame);
    if (it.path.size() >= 2) r->bag->path("/vsep/path", h, it.path);
    if (r->o.map_period_s > 0.0 && it.stamp_s >= r->next_map_s) {
      r->bag->markers("/vsep/map", map_markers(*engine.map_snapshot(), h));
      r->next_map_s = it.stamp_s + r->o.map_period_s;
    }
  };
  ob.on_end = [r](const Engine& engine, double t) {
    r->bag->markers("/vsep/map",
                    map_markers(*engine.map_snapshot(), r->header(t, r->o.world_frame)));
  };
  return ob;
}

std::size_t BagRecorder::finish() {
  Impl& r = *impl_;
  r.bag->close();
  const std::size_t n = r.bag->messages();
  std::error_code ec;
  std::filesystem::rename(r.partial, r.o.file, ec);
  if (ec)
    throw std::runtime_error("--record-bag " + r.o.file.string() +
                             ": cannot move the bag into "
                             "place: " +
                             ec.message());  // the destructor removes the partial
  r.bag.reset();
  return n;
}

}  // namespace vsep::ros1
