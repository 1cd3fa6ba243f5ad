// Writes the seed corpora of tests/fuzz/corpus/ (README.md here): small valid inputs of each
// target, built with vsep's own writers from the shipped data, so that libFuzzer starts from
// files that pass the first checks. Text seeds (scenes, configs) are copies of data/.
// Usage: fuzz_make_seeds CORPUS_DIR   (rerun when a file format changes; the output is
// deterministic).

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "vsep/io/map_file.hpp"
#include "vsep/io/octomap_io.hpp"
#if VSEP_WITH_ROS1
#include "vsep/ros1/bag_io.hpp"
#include "vsep/ros1/messages.hpp"
#endif

namespace fs = std::filesystem;
using namespace vsep;

namespace {

const fs::path kData = VSEP_DATA_DIR;

void write(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + p.string());
  std::printf("%s (%zu bytes)\n", p.c_str(), bytes.size());
}

std::string bytes_of(const std::vector<uint8_t>& v) {
  return {v.begin(), v.end()};
}
std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// A 1.6 m cube of a shipped map (its free, occupied, salient and inhibited voxels), with the
/// bounds of the cube: a small map of every voxel state.
VoxelGrid small_map() {
  const VoxelGrid big = io::load_map(kData / "maps" / "e_x_start.vsepmap");
  Vec3d centre = big.bounds().center();
  if (!big.salient_voxels().empty()) centre = big.center_of(big.salient_voxels().front());
  GridConfig c = big.config();
  c.bounds = {centre - Vec3d::Constant(0.8), centre + Vec3d::Constant(0.8)};
  c.margin_m = 0.2;
  VoxelGrid g(c);
  big.for_each_block([&](const BlockKey& bk, const VoxelBlock& b) {
    for (int i = 0; i < kBlockVoxels; ++i) {
      if (!b.is_known(i)) continue;
      const VoxelKey k = voxel_of(bk, i);
      if (!g.in_extent(k)) continue;
      const uint32_t idx = g.get_or_allocate(block_of(k));
      g.set_log_odds(idx, local_index(k), b.log_odds[i]);
      g.set_saliency(idx, local_index(k), b.saliency[i], b.saliency_state[i], b.salient_since[i]);
    }
  });
  return g;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1];
  // Text: the shipped scenes and configs; a config with --set lines; scan datasets.
  for (const auto& e : fs::directory_iterator(kData / "scenes"))
    if (e.path().extension() == ".yaml") write(out / "scene" / e.path().filename(), read(e.path()));
  for (const auto& e : fs::directory_iterator(kData / "configs"))
    write(out / "mission_config" / e.path().filename(), read(e.path()));
  write(out / "mission_config" / "with_sets.yaml",
        read(kData / "configs" / "table1.yaml") +
            "\n---set\nplanner.saliency.n_max=300\ncamera.fov_deg=[60, 90]\n"
            "saliency.ior_clock=seconds\nplanner.gaze.enabled=true\n");
  const std::string scans_v2 =
      "format: vsep-scans\nversion: 2\nresolution_m: 0.2\nmax_range_m: 5.0\n"
      "depth_scale_m: 0.001\nbounds: {min: [0, 0, 0], max: [4, 3, 2]}\n"
      "intrinsics: {fx: 6, fy: 6, cx: 3.5, cy: 2.5, width: 8, height: 6}\nscans:\n"
      "  - depth: depth.png\n    colour: colour.png\n    stamp_s: 0.25\n"
      "    T_W_C: [[0, 0, 1, 1], [-1, 0, 0, 1.5], [0, -1, 0, 1], [0, 0, 0, 1]]\n"
      "  - depth: fuzz.png\n    colour: colour.png\n    stamp_s: 0.5\n"
      "    T_W_C: [[0, 0, 1, 1], [-1, 0, 0, 1.5], [0, -1, 0, 1], [0, 0, 0, 1]]\n";
  std::vector<uint8_t> png;
  cv::imencode(".png", cv::Mat(6, 8, CV_16UC1, cv::Scalar(2500)), png);
  write(out / "scan_dataset" / "v2.yaml", scans_v2 + "\n---png\n" + bytes_of(png));
  write(out / "scan_dataset" / "room.yaml", read(kData / "scans" / "room" / "scans.yaml"));

  // Maps and OctoMap trees (the first byte picks .bt (even) or .ot (odd)).
  const VoxelGrid g = small_map();
  write(out / "map_file" / "small.vsepmap", bytes_of(io::encode_map(g)));
  const fs::path tmp = fs::temp_directory_path() / "vsep_fuzz_seeds";
  fs::create_directories(tmp);
  (void)io::write_octomap_bt(g, tmp / "small.bt");
  (void)io::write_octomap_ot(g, tmp / "small.ot");
  write(out / "octomap" / "small_bt", std::string(1, '\0') + read(tmp / "small.bt"));
  write(out / "octomap" / "small_ot", std::string(1, '\1') + read(tmp / "small.ot"));

  // Images: small PNGs of the shipped photos, with the trailing byte that selects decoding
  // (FuzzedDataProvider reads its choices from the end of the input).
  for (const char* name : {"astronaut.png", "chelsea.png"}) {
    cv::Mat img = cv::imread((kData / "images" / name).string(), cv::IMREAD_COLOR), small;
    cv::resize(img, small, {48, 32}, 0, 0, cv::INTER_AREA);
    std::vector<uint8_t> enc;
    cv::imencode(".png", small, enc);
    write(out / "saliency" / (std::string(name) + ".seed"), bytes_of(enc) + '\1');
  }
  // The input-driven targets: a few fixed random inputs.
  std::mt19937_64 rng(2026);
  for (const char* t : {"engine", "plan", "saliency"})
    for (int i = 0; i < 3; ++i) {
      std::string s(static_cast<std::size_t>(256) << (2 * i), '\0');
      for (char& ch : s)
        ch = static_cast<char>(rng());
      write(out / t / ("random_" + std::to_string(i)), s);
    }
#if VSEP_WITH_ROS1
  {
    const fs::path bag = tmp / "small.bag";
    {
      ros1::BagWriter w(bag.string());
      ros1::Header h{1, 1'000'000'000, "camera_optical_frame"};
      w.camera_info("/camera/depth/camera_info", ros1::camera_info({6.0, 6.0, 3.5, 2.5, 8, 6}, h));
      w.image("/camera/depth/image_raw", ros1::image(cv::Mat(6, 8, CV_32FC1, cv::Scalar(2.0f)), h));
      // 16UC1 millimetres, big-endian: the bytes as a camera driver on another machine writes.
      ros1::ImageMsg mm;
      mm.header = h;
      mm.width = 8;
      mm.height = 6;
      mm.step = 16;
      mm.encoding = "16UC1";
      mm.is_bigendian = 1;
      for (int i = 0; i < 48; ++i)
        mm.data.insert(mm.data.end(), {0x07, 0xd0});  // 2000 mm
      w.image("/camera/depth/image_mm", mm);
      w.image("/camera/rgb/image_raw", ros1::image(cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)), h));
      ros1::TransformMsg t;
      t.header = {1, 1'000'000'000, "world"};
      t.child_frame_id = "base_link";
      t.translation = {1.0, 1.0, 1.0};
      w.transforms("/tf", {t});
      w.text("/vsep/mission", 1'000'000'000, "{}");
      w.close();
    }
    write(out / "bag" / "small.bag", read(bag));
  }
#endif
  fs::remove_all(tmp);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
  return 1;
}
