#include "vsep/engine.hpp"

#include <tbb/task_arena.h>

#include <stdexcept>

#include "vsep/engine/kernel_gain_source.hpp"

namespace vsep {

namespace {
constexpr int kMaxStaleSnapshots = 3;
}  // namespace

struct Engine::Impl {
  Impl(const EngineConfig& c, const ModuleConfigs& m)
      : integrate_arena(c.threads == 0 ? tbb::task_arena::automatic : c.threads),
        plan_arena(c.threads == 0 ? tbb::task_arena::automatic : c.threads),
        perception(m.perception),
        evaluator(m.gains),
        planner(m.planner),
        mission_start(c.mission_start_s) {}

  // One arena per entry point, so that integrate() and plan() called from two threads do
  // not queue behind each other inside one arena.
  tbb::task_arena integrate_arena;
  tbb::task_arena plan_arena;
  mutable std::mutex map_mutex;   // guards perception (the live map) and map_version
  mutable std::mutex plan_mutex;  // serialises plan(); guards planner and the snapshot
  Perception perception;
  uint64_t map_version = 0;
  GainEvaluator evaluator;
  Planner planner;
  std::shared_ptr<const VoxelGrid> snapshot;  // guarded by plan_mutex
  uint64_t snapshot_version = ~uint64_t{0};   // guarded by plan_mutex
  std::optional<double> mission_start;        // guarded by map_mutex
  std::optional<double> plan_mission_start;
  int stale_plans = 0;  // plans in a row that found the map busy (plan_mutex)   // mission_start as
                        // plan() last saw it (plan_mutex)
};

Engine::Engine(const EngineConfig& config) : config_(config) {
  impl_ = std::make_unique<Impl>(config_, derive(config_));
}

Engine::~Engine() = default;

FrameResult Engine::integrate(const CameraFrame& frame) noexcept {
  try {
    std::lock_guard lock(impl_->map_mutex);
    FrameResult r =
        impl_->integrate_arena.execute([&] { return impl_->perception.integrate(frame); });
    // The map changed whenever the depth was integrated, even if a later step failed
    // (kInternalError after integration): plan() must not keep the older snapshot.
    if (r.map_changed) {
      ++impl_->map_version;
      if (!impl_->mission_start) impl_->mission_start = frame.stamp_s;
    }
    return r;
  } catch (const std::exception& e) {
    FrameResult r;
    r.status = FrameStatus::kInternalError;
    r.message = e.what();
    return r;
  } catch (...) {
    FrameResult r;
    r.status = FrameStatus::kInternalError;
    r.message = "unknown exception";
    return r;
  }
}

PlanResult Engine::plan(const PlanRequest& request, Deadline deadline) noexcept {
  try {
    std::lock_guard plan_lock(impl_->plan_mutex);
    {
      // While a frame is being integrated (the map mutex held for the whole pipeline, tens of
      // milliseconds on large frames), plan on the snapshot of the last frame boundary rather
      // than wait: waiting made plans return that much after their deadline (the soak test
      // found 15 ms at p99.9). Only the first plan, with no snapshot yet, waits.
      // Waits after kMaxStaleSnapshots plans in a row found it busy, so that a frame rate
      // whose integration takes the whole period cannot keep the planner on an old map.
      std::unique_lock lock(impl_->map_mutex, std::defer_lock);
      const bool wait = !impl_->snapshot || impl_->stale_plans >= kMaxStaleSnapshots;
      if (wait ? (lock.lock(), true) : lock.try_lock()) {
        impl_->stale_plans = 0;
        if (impl_->snapshot_version != impl_->map_version || !impl_->snapshot) {
          impl_->snapshot = std::make_shared<const VoxelGrid>(impl_->perception.map());
          impl_->snapshot_version = impl_->map_version;
        }
        if (!impl_->mission_start && std::isfinite(request.stamp_s))
          impl_->mission_start = request.stamp_s;
        impl_->plan_mission_start = impl_->mission_start;
      } else {
        ++impl_->stale_plans;
      }
    }
    const double mission_time =
        request.stamp_s - impl_->plan_mission_start.value_or(request.stamp_s);
    const std::shared_ptr<const VoxelGrid> map = impl_->snapshot;
    const KernelGainSource gains(impl_->evaluator, *map);
    return impl_->plan_arena.execute(
        [&] { return impl_->planner.plan(*map, gains, request.state, mission_time, deadline); });
  } catch (const std::exception& e) {
    PlanResult r;
    r.status = PlanStatus::kInternalError;
    r.message = e.what();
    return r;
  } catch (...) {
    PlanResult r;
    r.status = PlanStatus::kInternalError;
    r.message = "unknown exception";
    return r;
  }
}

std::shared_ptr<const VoxelGrid> Engine::map_snapshot() const {
  std::lock_guard lock(impl_->map_mutex);
  return std::make_shared<const VoxelGrid>(impl_->perception.map());
}

cv::Mat Engine::last_saliency() const {
  std::lock_guard lock(impl_->map_mutex);
  return impl_->perception.last_saliency().clone();
}

PlanPhase Engine::phase() const {
  std::lock_guard lock(impl_->plan_mutex);
  return impl_->planner.phase();
}

}  // namespace vsep
