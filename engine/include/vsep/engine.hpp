#pragma once
// vsep::Engine — the facade for flight software.
//
//   Engine engine(config);
//   engine.integrate(frame);                       // every camera frame (RGB, depth, pose, stamp)
//   PlanResult r = engine.plan({xi, stamp}, deadline);  // at every receding-horizon step
//
// integrate() runs the perception pipeline (perception.hpp); plan() runs one planner
// iteration (planner/planner.hpp) on a consistent view of the map and returns within a few
// milliseconds of the deadline with the best admissible result found so far. Neither
// throws: every outcome is a status (FrameStatus, PlanStatus). Only the constructor throws
// (std::invalid_argument naming the EngineConfig field; config.hpp).
//
// Thread safety: one thread may call integrate() while another calls plan(). The map is
// guarded by a mutex that integrate() holds while it changes the map; plan() holds it only
// to copy the map into its snapshot (a plain copy of the block storage, a fraction of a
// millisecond for room-sized maps, and skipped when no frame arrived since the last plan),
// then plans on the snapshot without the lock. When a frame is being integrated at that
// moment, plan() does not wait for it: it plans on the snapshot it already has (the map of
// an earlier frame boundary; the first plan() waits, having none, and so does a plan after
// three in a row found the map busy, so the snapshot cannot fall behind indefinitely). So plan() sees the
// map as of a frame boundary, never half a frame, its deadline does not stretch by a frame's
// integration, and integrate() waits for planning only for the length of a copy. Calls of the same
// method from two threads are serialised. Each runs inside its own tbb::task_arena of
// `threads` threads (one for integrate(), one for plan()); results do not depend on that
// number.
//
// Determinism: for a seed and the same sequence of calls, results are identical (with no
// deadline; a deadline cuts trees where the wall clock says).

#include <memory>
#include <mutex>
#include <optional>

#include "vsep/engine/config.hpp"
#include "vsep/engine/frame.hpp"
#include "vsep/engine/perception.hpp"
#include "vsep/engine/planner/planner.hpp"

namespace vsep {

struct PlanRequest {
  State4 state;          // the robot now
  double stamp_s = 0.0;  // now, on the frames' clock
};

class Engine {
 public:
  explicit Engine(const EngineConfig& config);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  /// Perception pipeline on one frame; a rejected frame changes nothing.
  [[nodiscard]] FrameResult integrate(const CameraFrame& frame) noexcept;
  /// One planning iteration on a snapshot of the map.
  [[nodiscard]] PlanResult plan(const PlanRequest& request,
                                Deadline deadline = no_deadline()) noexcept;

  /// A copy of the map as of the last integrated frame.
  [[nodiscard]] std::shared_ptr<const VoxelGrid> map_snapshot() const;
  /// S_ℓ of the last integrated frame.
  [[nodiscard]] cv::Mat last_saliency() const;
  [[nodiscard]] PlanPhase phase() const;
  [[nodiscard]] const EngineConfig& config() const { return config_; }

 private:
  struct Impl;
  EngineConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vsep
