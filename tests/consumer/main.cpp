// Flight software in miniature: feeds the Engine two synthetic camera frames (a flat grey wall
// 2.6 m in front of the camera), asks it for a path, and checks what the map holds. Links
// vsep::engine only (no simulator). Exit code 0 on success.

#include <cstdio>
#include <opencv2/core/mat.hpp>
#include <vsep/engine.hpp>
#include <vsep/engine/version.hpp>

int main() {
  vsep::EngineConfig config;
  config.map.bounds = {vsep::Vec3d(0, 0, 0), vsep::Vec3d(4, 4, 2)};
  config.planner.seed = 1;
  vsep::Engine engine(config);

  const vsep::PinholeIntrinsics K{40.0, 40.0, 31.5, 23.5, 64, 48};
  const vsep::State4 xi{vsep::Vec3d(0.5, 2.0, 1.0), 0.0};
  vsep::CameraFrame frame;
  frame.K = K;
  frame.T_W_C.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical axis along +x
  frame.T_W_C.translation() = xi.position;
  frame.depth_m = cv::Mat(K.height, K.width, CV_32FC1, cv::Scalar(2.6));
  frame.bgr = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int i = 0; i < 2; ++i) {
    frame.stamp_s = 0.25 * i;
    const vsep::FrameResult res = engine.integrate(frame);
    if (!res.ok()) {
      std::fprintf(stderr, "integrate failed: %s: %s\n", vsep::to_string(res.status),
                   res.message.c_str());
      return 1;
    }
  }

  const vsep::PlanResult plan = engine.plan({xi, frame.stamp_s});
  const bool planned = plan.status != vsep::PlanStatus::kInvalidInput &&
                       plan.status != vsep::PlanStatus::kInternalError;

  const auto map = engine.map_snapshot();
  const bool wall = vsep::is_occupied(map->state(vsep::Vec3d(3.1, 2.0, 1.0)));
  const bool free_space = map->state(vsep::Vec3d(2.0, 2.0, 1.0)) == vsep::VoxelState::kFree;
  std::printf(
      "vsep %s consumer: %llu occupied, %llu free, explored %.3f, wall %s, free space %s; plan: "
      "%s, %zu waypoints\n",
      vsep::version(), static_cast<unsigned long long>(map->counts_in_bounds().occupied),
      static_cast<unsigned long long>(map->counts_in_bounds().free), map->explored_fraction(),
      wall ? "yes" : "no", free_space ? "yes" : "no", vsep::to_string(plan.status),
      plan.path.size());
  if (!planned) std::fprintf(stderr, "plan failed: %s\n", plan.message.c_str());
  return wall && free_space && planned ? 0 : 1;
}
