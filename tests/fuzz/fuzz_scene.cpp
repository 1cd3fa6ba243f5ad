// Fuzz target: a scene file (io::parse_scene), then the world built from what it accepts and
// one small view rendered from its start pose.
// Contract (scene_file.hpp, world.hpp): bad text throws io::SceneFileError; a scene it
// accepts builds a sim::World and renders without throwing.

#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/sim/render.hpp"
#include "vsep/sim/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vsep;
  const std::string text(reinterpret_cast<const char*>(data), size);
  sim::SceneSpec spec;
  try {
    // Relative texture and mesh paths resolve against a directory that does not exist, so a
    // fuzzed scene cannot read the machine's files.
    spec = io::parse_scene(text, "/nonexistent/vsep-fuzz/scene.yaml");
  } catch (const io::SceneFileError&) {
    return 0;
  }
  const sim::World world(std::move(spec));
  PinholeIntrinsics K;
  K.width = 32;
  K.height = 24;
  K.fx = K.fy = 20.0;
  K.cx = 15.5;
  K.cy = 11.5;
  const Pose T_W_C = body_pose(world.start()) * camera_mount(0.3);
  const RenderedView v = render_rgbd(world.scene(), K, T_W_C, RenderConfig{});
  if (v.bgr.rows != K.height || v.depth_m.cols != K.width)
    vsep::fuzz::finding("render_rgbd returned an image of another size");
  (void)world.is_free(world.start().position);
  return 0;
}
