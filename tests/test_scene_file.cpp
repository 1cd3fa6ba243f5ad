// Scene files: a valid scene parses into the expected spec; every kind of mistake fails with
// the file, the line and what was wrong.

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "support/test_paths.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/sim/world.hpp"

namespace vsep {
namespace {

// Parsed yaw in degrees converted to radians: double rounding.
constexpr double kAngleTolerance_rad = 1e-12;
// Parsed part pose (relative precision of isApprox): double rounding.
constexpr double kPoseTolerance = 1e-12;
// Embree hit distance in float, half a metre along the ray.
constexpr double kHitTolerance_m = 1e-5;

constexpr double kPi = 3.14159265358979323846;

/// A scene with a marker "#<" on the line where the error is expected.
std::string scene_with(const std::string& objects,
                       const std::string& start = "{position: [1, 1, 1], yaw_deg: 90}",
                       const std::string& extra = "") {
  return "vsep_scene: 1\n"
         "name: test\n"
         "bounds: {min: [0, 0, 0], max: [6, 4, 2]}\n"
         "start: " +
         start + "\n" + extra +
         "objects:\n"
         "  - {name: floor, box: {center: [3, 2, -0.05], size: [6, 4, 0.1]}}\n" +
         objects;
}

int marker_line(const std::string& text) {
  int line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text.compare(i, 2, "#<") == 0) return line;
    if (text[i] == '\n') ++line;
  }
  return -1;
}

/// Parses `text` as file "dir/bad.yaml" and checks the message names file, line and `what`.
void expect_error(const std::string& text, const std::string& what,
                  const std::filesystem::path& dir = "/nonexistent") {
  const int line = marker_line(text);
  ASSERT_GT(line, 0) << "test scene has no #< marker";
  try {
    (void)io::parse_scene(text, dir / "bad.yaml");
    ADD_FAILURE() << "expected SceneFileError containing '" << what << "'";
  } catch (const io::SceneFileError& e) {
    const std::string msg = e.what();
    const std::string where = (dir / "bad.yaml").string() + ":" + std::to_string(line) + ":";
    EXPECT_EQ(msg.rfind(where, 0), 0u) << "message: " << msg << "\nwanted prefix: " << where;
    EXPECT_NE(msg.find(what), std::string::npos) << "message: " << msg << "\nwanted: " << what;
    std::printf("  %s\n", msg.c_str());
  }
}

TEST(SceneFile, ParsesAValidSceneIntoTheSpec) {
  const std::string text = scene_with(
      "  - name: poster\n"
      "    salient: true\n"
      "    quad: {center: [5.99, 2, 1], size: [0.8, 0.6], normal: [-1, 0, 0]}\n"
      "    texture: {pattern: portrait, size_px: [48, 64], seed: 3}\n"
      "  - name: person\n"
      "    position: [3, 3, 0]\n"
      "    yaw_deg: 90\n"
      "    colour: \"#ff8000\"\n"
      "    parts:\n"
      "      - box: {center: [1, 0, 0.5], size: [0.2, 0.3, 1.0]}\n"
      "      - {sphere: {center: [1, 0, 1.2], radius: 0.1}, colour: [0, 0, 1]}\n"
      "  - {name: can, cylinder: {center: [5, 0.5, 0.25], radius: 0.1, height: 0.5, segments: "
      "12}}\n");
  const sim::SceneSpec s = io::parse_scene(text, "/tmp/scene.yaml");
  EXPECT_EQ(s.name, "test");
  EXPECT_TRUE(s.bounds.max.isApprox(Vec3d(6, 4, 2)));
  EXPECT_NEAR(s.start.yaw_rad, kPi / 2, kAngleTolerance_rad);
  ASSERT_EQ(s.objects.size(), 4u);
  const sim::ObjectSpec& poster = s.objects[1];
  EXPECT_TRUE(poster.salient);
  ASSERT_EQ(poster.parts.size(), 1u);
  EXPECT_EQ(poster.parts[0].kind, sim::ShapeKind::kQuad);
  EXPECT_EQ(poster.parts[0].appearance.texture.cols, 48);
  // Quad frame: normal -x, up +z, right = up x normal = -y (seen from x < 5.99, the
  // viewer's right is -y).
  EXPECT_TRUE(poster.parts[0].T_W_P.linear().col(2).isApprox(-Vec3d::UnitX()));
  EXPECT_TRUE(poster.parts[0].T_W_P.linear().col(1).isApprox(Vec3d::UnitZ()));
  EXPECT_TRUE(poster.parts[0].T_W_P.linear().col(0).isApprox(-Vec3d::UnitY()));
  const sim::ObjectSpec& person = s.objects[2];
  EXPECT_FALSE(person.salient);
  ASSERT_EQ(person.parts.size(), 2u);
  // Group transform: (1, 0, 0.5) yawed by 90 degrees about z, then moved to (3, 3, 0).
  EXPECT_TRUE(person.parts[0].T_W_P.translation().isApprox(Vec3d(3, 4, 0.5), kPoseTolerance));
  EXPECT_TRUE(person.parts[0].appearance.rgb.isApprox(Vec3f(1, 128 / 255.f, 0)));  // inherited
  EXPECT_TRUE(person.parts[1].appearance.rgb.isApprox(Vec3f(0, 0, 1)));            // overridden
  EXPECT_EQ(s.objects[3].name, "can");
  EXPECT_EQ(s.objects[3].parts[0].segments, 12);
  EXPECT_NO_THROW(sim::World{s});
}

TEST(SceneFile, LoadsPngTexturesAndObjMeshesRelativeToTheSceneFile) {
  const auto dir = test::temp_dir("scene_file");
  cv::Mat img(4, 6, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imwrite((dir / "tex.png").string(), img));
  std::ofstream(dir / "tri.obj")
      << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
         "f 1/1 2/2 3/3 4/4\n";
  std::ofstream(dir / "scene.yaml") << scene_with(
      "  - name: tile\n"
      "    mesh: {file: tri.obj, position: [2, 2, 0.5], yaw_deg: 0, scale: 0.5}\n"
      "    texture: {file: tex.png}\n");
  const sim::SceneSpec s = io::load_scene(dir / "scene.yaml");
  const sim::PartSpec& p = s.objects.at(1).parts.at(0);
  EXPECT_EQ(p.kind, sim::ShapeKind::kMesh);
  EXPECT_EQ(p.mesh_vertices.size(), 4u);
  EXPECT_EQ(p.mesh_triangles.size(), 2u);  // the quad face, triangulated
  ASSERT_EQ(p.mesh_uv.size(), 4u);
  // Scaled by 0.5, and each vertex keeps its own texture coordinate (the OBJ's vt).
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_TRUE((2.0f * p.mesh_vertices[i]).head<2>().isApprox(p.mesh_uv[i])) << i;
  EXPECT_EQ(p.appearance.texture.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
  const sim::World world(s);
  WorldRay down;
  down.origin = Vec3f(2.25f, 2.25f, 1.0f);
  down.dir = -Vec3f::UnitZ();
  EXPECT_EQ(world.scene().intersect(down).object, 1u);
  EXPECT_NEAR(world.scene().intersect(down).t, 0.5, kHitTolerance_m);
  std::filesystem::remove_all(dir);
}

TEST(SceneFile, ErrorsNameTheFileTheLineAndTheProblem) {
  // Unknown key (a typo).
  expect_error(scene_with("  - {name: b, box: {center: [1, 2, 0.5], sise: [1, 1, 1]}}  #<\n"),
               "unknown key 'sise'");
  expect_error("vsep_scene: 1\ncolour: red  #<\n", "unknown key 'colour'");
  // Wrong types.
  expect_error(scene_with("  - {name: b, box: {center: [1, 2, 0.5], size: big}}  #<\n"),
               "expected a list of 3 numbers");
  expect_error(
      scene_with(
          "  - name: b\n    salient: maybe  #<\n    box: {center: [3, 3, 1], size: [1, 1, 1]}\n"),
      "expected true or false");
  expect_error(scene_with("  - {name: b, box: {center: [3, x, 1], size: [1, 1, 1]}}  #<\n"),
               "expected a number");
  expect_error(
      scene_with(
          "  - {name: b, colour: \"#12345\", box: {center: [3, 3, 1], size: [1, 1, 1]}}  #<\n"),
      "expected a colour");
  // Missing keys, duplicates, shapes.
  expect_error(scene_with("  - {name: b, box: {center: [3, 3, 1]}}  #<\n"), "missing key 'size'");
  expect_error(
      scene_with("  - {name: b, box: {center: [3, 3, 1], size: [1, 1, 1], size: [2, 2, 2]}}  #<\n"),
      "duplicate key 'size'");
  expect_error(scene_with("  - {name: floor, box: {center: [3, 3, 1], size: [1, 1, 1]}}  #<\n"),
               "duplicate object name");
  expect_error(scene_with("  - {name: b, colour: [1, 0, 0]}  #<\n"), "needs one shape");
  // Degenerate geometry and NaN.
  expect_error(scene_with("  - {name: b, box: {center: [3, 3, 1], size: [1, 0, 1]}}  #<\n"),
               "box size must be > 0");
  expect_error(
      scene_with("  - {name: b, cylinder: {center: [3, 3, 1], radius: 0.1, height: -1}}  #<\n"),
      "must be > 0");
  expect_error(scene_with("  - {name: b, box: {center: [3, .nan, 1], size: [1, 1, 1]}}  #<\n"),
               "must be finite");
  expect_error(scene_with("  - {name: b, quad: {center: [3, 3, 1], size: [1, 1], normal: [0, 0, "
                          "1], up: [0, 0, 2]}}  #<\n"),
               "parallel");
  expect_error("vsep_scene: 1\nbounds: {min: [0, 0, 0], max: [6, 0, 2]}  #<\n",
               "max must be greater than min");
  // Missing files and references.
  expect_error(scene_with("  - {name: b, quad: {center: [3, 3, 1], size: [1, 1], normal: [1, 0, "
                          "0]}, texture: {file: "
                          "nope.png}}  #<\n"),
               "file 'nope.png' not found");
  expect_error(scene_with("  - {name: b, mesh: {file: chair.obj}}  #<\n"),
               "file 'chair.obj' not found");
  expect_error(
      scene_with("  - {name: b, box: {center: [3, 3, 1], size: [1, 1, 1]}, texture: wood}  #<\n"),
      "no texture named 'wood'");
  expect_error(scene_with("", "{position: [1, 1, 1]}", "textures:\n  t: {pattern: plaid}  #<\n"),
               "unknown pattern 'plaid'");
  // Objects outside the bounds; start states outside the bounds or inside an object.
  expect_error(scene_with("  - {name: far, box: {center: [9, 2, 1], size: [1, 1, 1]}}  #<\n"),
               "lies outside the bounds");
  expect_error(scene_with("  - {name: crate, box: {center: [1.3, 1, 1], size: [0.4, 0.4, 0.4]}}\n",
                          "{position: [1, 1, 1]}  #<"),
               "collides with object 'crate' (line 7)");
  expect_error(scene_with("  - {name: big, box: {center: [1, 1, 1], size: [1.5, 1.5, 1.5]}}\n",
                          "{position: [1, 1, 1]}  #<"),
               "collides with object 'big'");  // entirely inside the solid
  expect_error(scene_with("", "{position: [0.2, 1, 1]}  #<"), "not inside the bounds");
  // Syntax errors and versions.
  expect_error("vsep_scene: 1\nname: a: b  #<\n", "YAML syntax error");
  expect_error("vsep_scene: 2  #<\n", "unsupported format version 2");
}

TEST(SceneFile, ReportsUnreadableFiles) {
  const auto dir = test::temp_dir("scene_file_bad");
  std::ofstream(dir / "broken.png") << "not a png";
  std::ofstream(dir / "empty.obj") << "# nothing\n";
  expect_error(scene_with("  - {name: b, quad: {center: [3, 3, 1], size: [1, 1], normal: [1, 0, "
                          "0]}, texture: {file: "
                          "broken.png}}  #<\n"),
               "cannot read image", dir);
  expect_error(scene_with("  - {name: b, mesh: {file: empty.obj}}  #<\n"), "has no faces", dir);
  EXPECT_THROW((void)io::load_scene(dir / "missing.yaml"), io::SceneFileError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vsep
