// Map export: the PLY parses back with the right counts, positions and Fig. 6 colours; the
// rendered PNG has the requested size, shows a salient voxel in orange where it projects,
// and carries the path polyline; write errors name the file.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "support/test_paths.hpp"
#include "vsep/io/map_export.hpp"

namespace vsep {
namespace {

// Orange pixel count vs the rough area estimate 4 (r f_x / 2.5 m)^2 of the poster: relative.
constexpr double kPixelAreaRelTolerance = 0.15;

using ::testing::HasSubstr;

constexpr double kResolutionM = 0.2;

void set_voxel(VoxelGrid& g, const Vec3d& p_W, SaliencyState s) {
  const VoxelKey k = g.key_of(p_W);
  const uint32_t b = g.get_or_allocate(block_of(k));
  g.set_log_odds(b, local_index(k), g.log_odds_max());
  if (s != SaliencyState::kNone)
    g.set_saliency(b, local_index(k), s == SaliencyState::kNormal ? 10.0f : 200.0f, s, 0.0f);
}

struct TestMap {
  VoxelGrid grid;
  std::size_t normal = 0, salient = 0, inhibited = 0;
};

/// A wall in the plane x = 3.1 (y, z in [1, 3)), normal, with a 2 x 2 salient poster at
/// y, z in [1.8, 2.2) and one inhibited voxel; plus one free voxel that must not show.
TestMap test_map() {
  GridConfig c;
  c.resolution_m = kResolutionM;
  c.bounds = Aabb{Vec3d::Zero(), Vec3d(4, 4, 4)};
  TestMap m{VoxelGrid(c)};
  for (double y = 1.1; y < 3.0; y += kResolutionM)
    for (double z = 1.1; z < 3.0; z += kResolutionM) {
      const bool poster = y > 1.8 && y < 2.2 && z > 1.8 && z < 2.2;
      const bool inhibited = std::abs(y - 1.1) < 1e-9 && std::abs(z - 1.1) < 1e-9;
      const SaliencyState s = poster      ? SaliencyState::kSalient
                              : inhibited ? SaliencyState::kInhibited
                                          : SaliencyState::kNormal;
      set_voxel(m.grid, Vec3d(3.1, y, z), s);
      (poster ? m.salient : inhibited ? m.inhibited : m.normal) += 1;
    }
  const VoxelKey free = m.grid.key_of(Vec3d(1.1, 1.1, 1.1));
  m.grid.set_log_odds(m.grid.get_or_allocate(block_of(free)), local_index(free),
                      m.grid.log_odds_min());
  return m;
}

struct ParsedPly {
  std::map<std::string, std::size_t> elements;
  std::vector<std::string> header_lines;
  std::vector<Vec3f> positions;
  std::vector<io::Rgb8> colours;
  std::vector<std::vector<int32_t>> faces;
};

/// A minimal reader for the layout encode_map_ply writes (checked against its header).
ParsedPly parse_ply(const std::vector<uint8_t>& bytes) {
  ParsedPly p;
  const std::string text(bytes.begin(), bytes.end());
  const std::size_t end = text.find("end_header\n");
  EXPECT_NE(end, std::string::npos);
  std::istringstream header(text.substr(0, end));
  for (std::string line; std::getline(header, line);) {
    p.header_lines.push_back(line);
    std::istringstream ls(line);
    std::string word, name;
    std::size_t n = 0;
    if (ls >> word && word == "element" && ls >> name >> n) p.elements[name] = n;
  }
  std::size_t at = end + std::strlen("end_header\n");
  const auto get = [&](auto& v) {
    std::memcpy(&v, bytes.data() + at, sizeof(v));
    at += sizeof(v);
  };
  const auto count = [&](const std::string& e) {
    const auto it = p.elements.find(e);
    return it == p.elements.end() ? std::size_t{0} : it->second;
  };
  for (std::size_t i = 0; i < count("vertex"); ++i) {
    Vec3f x;
    io::Rgb8 c;
    get(x.x()), get(x.y()), get(x.z()), get(c.r), get(c.g), get(c.b);
    p.positions.push_back(x);
    p.colours.push_back(c);
  }
  for (std::size_t i = 0; i < count("face"); ++i) {
    uint8_t n = 0;
    get(n);
    std::vector<int32_t> f(n);
    for (int32_t& k : f)
      get(k);
    p.faces.push_back(f);
  }
  EXPECT_EQ(at, bytes.size()) << "trailing bytes after the last element";
  return p;
}

TEST(MapExport, PlyCubesParseBackWithCountsPositionsAndFig6Colours) {
  const TestMap m = test_map();
  const std::filesystem::path path = test::temp_dir("map_export") / "map.ply";
  const io::PlyStats stats = io::write_map_ply(m.grid, path);
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  const ParsedPly p = parse_ply(bytes);

  const std::size_t voxels = m.normal + m.salient + m.inhibited;
  EXPECT_EQ(stats.voxels, voxels);
  EXPECT_THAT(p.header_lines, ::testing::Contains("format binary_little_endian 1.0"));
  EXPECT_THAT(p.header_lines, ::testing::Contains("property list uchar int vertex_indices"));
  ASSERT_EQ(p.elements.at("vertex"), 8 * voxels);
  ASSERT_EQ(p.elements.at("face"), 6 * voxels);
  std::map<std::tuple<int, int, int>, std::size_t> by_colour;
  for (const io::Rgb8& c : p.colours)
    ++by_colour[{c.r, c.g, c.b}];
  const auto key = [](io::Rgb8 c) { return std::tuple<int, int, int>{c.r, c.g, c.b}; };
  EXPECT_EQ(by_colour[key(io::kNormalRgb)], 8 * m.normal);
  EXPECT_EQ(by_colour[key(io::kSalientRgb)], 8 * m.salient);
  EXPECT_EQ(by_colour[key(io::kInhibitedRgb)], 8 * m.inhibited);
  EXPECT_EQ(by_colour.size(), 3u) << "only the three Fig. 6 colours";

  // Every cube is an axis-aligned box of edge r around an occupied voxel centre, and every
  // face is a quad of its own 8 vertices with the outward normal (counter-clockwise).
  constexpr float kTolM = 1e-5f;
  for (std::size_t v = 0; v < voxels; ++v) {
    Vec3f lo = p.positions[8 * v], hi = lo;
    for (int c = 1; c < 8; ++c) {
      lo = lo.cwiseMin(p.positions[8 * v + c]);
      hi = hi.cwiseMax(p.positions[8 * v + c]);
    }
    EXPECT_NEAR((hi - lo).maxCoeff(), kResolutionM, kTolM);
    EXPECT_NEAR((hi - lo).minCoeff(), kResolutionM, kTolM);
    const Vec3d centre = (0.5f * (lo + hi)).cast<double>();
    EXPECT_TRUE(is_occupied(m.grid.state(centre)));
    for (int f = 0; f < 6; ++f) {
      const std::vector<int32_t>& q = p.faces[6 * v + f];
      ASSERT_EQ(q.size(), 4u);
      const Vec3f a = p.positions[q[0]], b = p.positions[q[1]], c = p.positions[q[2]];
      for (const int32_t k : q)
        EXPECT_EQ(k / 8, static_cast<int32_t>(v));
      const Vec3f n = (b - a).cross(c - a);
      const Vec3f face_centre = 0.5f * (a + c);
      EXPECT_GT(n.dot(face_centre - centre.cast<float>()), 0.0f) << "voxel " << v << " face " << f;
    }
  }
}

TEST(MapExport, PlyPointsAndInBoundsFilter) {
  const TestMap m = test_map();
  io::PlyOptions o;
  o.geometry = io::PlyGeometry::kPoints;
  io::PlyStats stats;
  const ParsedPly p = parse_ply(io::encode_map_ply(m.grid, o, &stats));
  EXPECT_EQ(p.elements.at("vertex"), m.normal + m.salient + m.inhibited);
  EXPECT_EQ(p.elements.count("face"), 0u);
  for (const Vec3f& x : p.positions)
    EXPECT_TRUE(is_occupied(m.grid.state(x.cast<double>())));

  // A voxel in the margin (outside V^E) is dropped by in_bounds_only.
  TestMap with_margin = test_map();
  set_voxel(with_margin.grid, Vec3d(4.3, 2.0, 2.0), SaliencyState::kNone);
  o.in_bounds_only = true;
  EXPECT_EQ(io::encode_map_ply(with_margin.grid, o).size(), io::encode_map_ply(m.grid, o).size());
  o.in_bounds_only = false;
  EXPECT_GT(io::encode_map_ply(with_margin.grid, o).size(), io::encode_map_ply(m.grid, o).size());
  o.cube_scale = 0.0;
  EXPECT_THROW((void)io::encode_map_ply(m.grid, o), std::invalid_argument);
}

bool is_orange(const cv::Vec3b& bgr) {
  // kSalientRgb (255, 140, 0) times a shade factor (also on the darkened voxel edges): red
  // dominant, green about half of it, no blue.
  const double r = bgr[2], g = bgr[1], b = bgr[0];
  return r > 40 && g > 0.4 * r && g < 0.7 * r && b < 0.15 * r;
}

std::size_t count_pixels(const cv::Mat& bgr, bool (*pred)(const cv::Vec3b&)) {
  std::size_t n = 0;
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u)
      n += pred(bgr.at<cv::Vec3b>(v, u)) ? 1 : 0;
  return n;
}

TEST(MapExport, PngHasTheSizeAndShowsTheSalientVoxelsInOrangeWhereTheyProject) {
  const TestMap m = test_map();
  io::MapRenderOptions o;
  o.width_px = 320;
  o.height_px = 200;
  // Facing the wall from x = 0.5 (camera z along +x, x right = -y, y down = -z).
  Pose T = Pose::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.translation() = Vec3d(0.5, 2.0, 2.0);
  o.T_W_C = T;
  const std::filesystem::path path = test::temp_dir("map_export") / "front.png";
  const cv::Mat returned = io::render_map_png(m.grid, path, o);
  const cv::Mat png = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 320);
  EXPECT_EQ(png.rows, 200);
  EXPECT_EQ(cv::norm(png, returned, cv::NORM_INF), 0.0) << "the file holds the returned image";

  // The poster's centre (x = 3.0 face, y = z = 2) projects to the image centre.
  const io::MapCamera cam = io::map_camera(m.grid, o);
  const Vec3d p_C = cam.T_W_C.inverse() * Vec3d(3.0, 2.0, 2.0);
  const int u = static_cast<int>(std::lround(cam.K.fx * p_C.x() / p_C.z() + cam.K.cx));
  const int v = static_cast<int>(std::lround(cam.K.fy * p_C.y() / p_C.z() + cam.K.cy));
  const cv::Vec3b centre = png.at<cv::Vec3b>(v, u);
  EXPECT_TRUE(is_orange(centre)) << "pixel (" << u << ", " << v << ") = " << centre;
  // The wall is blue: a pixel on a normal voxel well away from the poster.
  const Vec3d q_C = cam.T_W_C.inverse() * Vec3d(3.0, 2.7, 2.7);
  const cv::Vec3b wall =
      png.at<cv::Vec3b>(static_cast<int>(std::lround(cam.K.fy * q_C.y() / q_C.z() + cam.K.cy)),
                        static_cast<int>(std::lround(cam.K.fx * q_C.x() / q_C.z() + cam.K.cx)));
  EXPECT_GT(wall[0], 2 * wall[2]) << wall;
  // The poster's 4 voxels cover about (4 * 0.2^2 m^2) at 2.5 m: expected pixel area.
  const double expected = 4 * std::pow(kResolutionM * cam.K.fx / 2.5, 2);
  const auto orange = static_cast<double>(count_pixels(png, is_orange));
  std::printf("orange pixels %.0f, expected about %.0f\n", orange, expected);
  EXPECT_NEAR(orange, expected, kPixelAreaRelTolerance * expected);
}

TEST(MapExport, AutomaticViewFramesTheMapAndThePathIsDrawn) {
  const TestMap m = test_map();
  io::MapRenderOptions o;
  o.width_px = 400;
  o.height_px = 300;
  o.azimuth_deg = 180.0;  // from -x, looking at the wall's front with the poster
  o.elevation_deg = 20.0;
  const cv::Mat plain = io::render_map(m.grid, o);
  EXPECT_GT(count_pixels(plain, is_orange), 100u);

  // Everything drawn stays inside the image: the border rows and columns are background.
  for (int u = 0; u < plain.cols; ++u) {
    EXPECT_EQ(plain.at<cv::Vec3b>(0, u), cv::Vec3b(255, 255, 255));
    EXPECT_EQ(plain.at<cv::Vec3b>(plain.rows - 1, u), cv::Vec3b(255, 255, 255));
  }

  const auto magenta = [](const cv::Vec3b& c) { return c[2] > 200 && c[1] < 60 && c[0] > 200; };
  EXPECT_EQ(count_pixels(plain, magenta), 0u);
  o.path_W = {Vec3d(2.5, 1.2, 1.2), Vec3d(2.5, 2.8, 1.2), Vec3d(2.5, 2.8, 2.8)};
  o.path_colour = io::Rgb8{255, 0, 255};
  o.markers = {io::MapMarker{Vec3d(2.5, 1.2, 1.2), io::Rgb8{255, 0, 255}, 5}};
  const cv::Mat with_path = io::render_map(m.grid, o);
  // The midpoint of the first segment is drawn in the path colour.
  const io::MapCamera cam = io::map_camera(m.grid, o);
  const Vec3d mid_C = cam.T_W_C.inverse() * Vec3d(2.5, 2.0, 1.2);
  const int u = static_cast<int>(std::lround(cam.K.fx * mid_C.x() / mid_C.z() + cam.K.cx));
  const int v = static_cast<int>(std::lround(cam.K.fy * mid_C.y() / mid_C.z() + cam.K.cy));
  EXPECT_TRUE(magenta(with_path.at<cv::Vec3b>(v, u))) << with_path.at<cv::Vec3b>(v, u);
  const std::size_t path_pixels = count_pixels(with_path, magenta);
  std::printf("path pixels %zu\n", path_pixels);
  EXPECT_GT(path_pixels, 200u);
}

TEST(MapExport, ErrorsNameTheFileAndBadOptionsTheField) {
  const TestMap m = test_map();
  const std::filesystem::path bad = test::temp_dir("map_export") / "no_such_dir" / "map.ply";
  try {
    (void)io::write_map_ply(m.grid, bad);
    FAIL() << "expected MapExportError";
  } catch (const io::MapExportError& e) {
    EXPECT_THAT(e.what(), HasSubstr(bad.string()));
  }
  io::MapRenderOptions o;
  o.width_px = 0;
  try {
    (void)io::render_map(m.grid, o);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("width_px"));
  }
}

}  // namespace
}  // namespace vsep
