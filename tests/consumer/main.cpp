// Integrates one synthetic depth image (a wall 2.6 m in front of the camera) into a grid,
// saves and reloads the map, and checks what it finds. Exit code 0 on success.

#include <cstdio>
#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <vsep/engine/version.hpp>
#include <vsep/io/map_file.hpp>
#include <vsep/kernels/depth_integration.hpp>

int main() {
  vsep::GridConfig gc;
  gc.resolution_m = 0.2;
  gc.bounds = {vsep::Vec3d(0, 0, 0), vsep::Vec3d(4, 4, 2)};
  vsep::VoxelGrid grid(gc);

  const vsep::PinholeIntrinsics K{40.0, 40.0, 15.5, 11.5, 32, 24};
  vsep::Pose T_W_C = vsep::Pose::Identity();
  T_W_C.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // looking along +x
  T_W_C.translation() = vsep::Vec3d(0.5, 2.0, 1.0);
  const cv::Mat depth(K.height, K.width, CV_32FC1, cv::Scalar(2.6));
  for (int i = 0; i < 2; ++i) {
    const vsep::IntegrationResult res =
        vsep::integrate_depth(grid, depth, K, T_W_C, vsep::IntegrationConfig{});
    if (!res.ok()) {
      std::fprintf(stderr, "integration failed: %s\n", res.message.c_str());
      return 1;
    }
  }
  const auto path = std::filesystem::temp_directory_path() / "vsep_consumer.vsepmap";
  vsep::io::save_map(grid, path);
  const vsep::VoxelGrid loaded = vsep::io::load_map(path);
  std::filesystem::remove(path);
  const bool wall = vsep::is_occupied(loaded.state(vsep::Vec3d(3.1, 2.0, 1.0)));
  const bool free_space = loaded.state(vsep::Vec3d(2.0, 2.0, 1.0)) == vsep::VoxelState::kFree;
  std::printf("vsep %s consumer: %llu occupied, %llu free, explored %.3f, wall %s, free space %s\n",
              vsep::version(), static_cast<unsigned long long>(loaded.counts_in_bounds().occupied),
              static_cast<unsigned long long>(loaded.counts_in_bounds().free),
              loaded.explored_fraction(), wall ? "yes" : "no", free_space ? "yes" : "no");
  return wall && free_space ? 0 : 1;
}
