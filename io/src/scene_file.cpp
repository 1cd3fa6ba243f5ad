#include "vsep/io/scene_file.hpp"

#include <tiny_obj_loader.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

#include "vsep/io/atomic_file.hpp"
#include "vsep/sim/texture.hpp"
#include "vsep/sim/world.hpp"
#include "yaml_reader.hpp"

namespace vsep::io {
namespace {

using detail::join;

namespace fs = std::filesystem;
using sim::Appearance;
using sim::ObjectSpec;
using sim::PartSpec;
using sim::SceneSpec;
using sim::ShapeKind;

constexpr double kDegToRad = std::numbers::pi / 180.0;

std::string number_text(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string fmt(const Vec3d& v) {
  std::ostringstream s;
  s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

/// Parsing context: the file name for messages and the directory for relative paths.
class Parser : public detail::YamlReader<SceneFileError> {
 public:
  explicit Parser(fs::path file) : YamlReader(file), dir_(file.parent_path()) {}

  /// "#rrggbb" or [r, g, b] in [0, 1].
  Vec3f colour(const YAML::Node& n, const std::string& path) const {
    if (n.IsScalar()) {
      const std::string s = n.Scalar();
      const bool hex =
          s.size() == 7 && s[0] == '#' && std::all_of(s.begin() + 1, s.end(), [](char c) {
            return std::isxdigit(static_cast<unsigned char>(c));
          });
      if (!hex)
        fail(n, path, "expected a colour \"#rrggbb\" or [r, g, b] in [0, 1] (got '" + s + "')");
      Vec3f c;
      for (int i = 0; i < 3; ++i)
        c[i] = static_cast<float>(
                   std::stoi(s.substr(1 + 2 * static_cast<std::size_t>(i), 2), nullptr, 16)) /
               255.0f;
      return c;
    }
    const Vec3d c = vec3(n, path);
    if ((c.array() < 0.0).any() || (c.array() > 1.0).any())
      fail(n, path, "colour components must be in [0, 1]");
    return c.cast<float>();
  }

  fs::path existing_file(const YAML::Node& n, const std::string& path) const {
    const fs::path rel = string(n, path);
    const fs::path full = rel.is_absolute() ? rel : dir_ / rel;
    std::error_code ec;
    if (!fs::is_regular_file(full, ec))
      fail(n, path, "file '" + rel.string() + "' not found (looked for " + full.string() + ")");
    return full;
  }

  // ---- textures --------------------------------------------------------------------------

  cv::Mat texture_spec(const YAML::Node& n, const std::string& path) const {
    expect_map(n, path,
               {"file", "pattern", "colour", "colours", "size_px", "amplitude", "feature_px",
                "angle_deg", "seed"});
    if (n["file"] && n["pattern"]) fail(n, path, "give either 'file' or 'pattern', not both");
    if (n["file"]) {
      for (const char* k :
           {"colour", "colours", "size_px", "amplitude", "feature_px", "angle_deg", "seed"})
        if (n[k])
          fail(n[k], path, std::string("'") + k + "' only applies to a pattern, not to a file");
      const fs::path f = existing_file(n["file"], sub(path, "file"));
      cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
      if (img.empty()) fail(n["file"], sub(path, "file"), "cannot read image '" + f.string() + "'");
      return img;
    }
    if (!n["pattern"]) fail(n, path, "missing key 'pattern' (or 'file')");
    sim::PatternSpec spec;
    const std::string name = string(n["pattern"], sub(path, "pattern"));
    const auto p = sim::pattern_from_string(name);
    if (!p)
      fail(n["pattern"], sub(path, "pattern"),
           "unknown pattern '" + name +
               "' (expected noise, checker, stripes, gradient, painting, landscape, portrait, "
               "warning, prohibition or fire)");
    spec.pattern = *p;
    if (n["colour"] && n["colours"]) fail(n, path, "give either 'colour' or 'colours', not both");
    if (n["colour"]) spec.colours.push_back(colour(n["colour"], sub(path, "colour")));
    if (const YAML::Node c = n["colours"]) {
      if (!c.IsSequence() || c.size() == 0)
        fail(c, sub(path, "colours"), "expected a list of colours");
      for (std::size_t i = 0; i < c.size(); ++i)
        spec.colours.push_back(colour(c[i], sub(path, "colours") + "[" + std::to_string(i) + "]"));
      if (spec.pattern == sim::Pattern::kStripes && spec.colours.size() < 2)
        fail(c, sub(path, "colours"), "stripes need at least 2 colours");
    }
    if (const YAML::Node s = n["size_px"]) {
      if (!s.IsSequence() || s.size() != 2)
        fail(s, sub(path, "size_px"), "expected [width, height] in pixels");
      spec.width_px = integer(s[0], sub(path, "size_px[0]"), 8, 4096);
      spec.height_px = integer(s[1], sub(path, "size_px[1]"), 8, 4096);
    }
    if (const YAML::Node a = n["amplitude"]) {
      spec.amplitude = number(a, sub(path, "amplitude"));
      if (spec.amplitude < 0.0 || spec.amplitude > 1.0)
        fail(a, sub(path, "amplitude"), "must be in [0, 1]");
    }
    if (n["feature_px"]) spec.feature_px = positive(n["feature_px"], sub(path, "feature_px"));
    if (n["angle_deg"]) spec.angle_deg = number(n["angle_deg"], sub(path, "angle_deg"));
    if (n["seed"])
      spec.seed = static_cast<uint64_t>(integer(n["seed"], sub(path, "seed"), 0, 1 << 30));
    try {
      return sim::make_pattern(spec);
    } catch (const std::invalid_argument& e) {
      fail(n, path, e.what());
    }
  }

  /// A texture reference: the name of an entry of `textures:` or an inline spec.
  cv::Mat texture(const YAML::Node& n, const std::string& path) const {
    if (n.IsScalar()) {
      const auto it = textures_.find(n.Scalar());
      if (it == textures_.end())
        fail(n, path, "no texture named '" + n.Scalar() + "' in 'textures'");
      return it->second;
    }
    return texture_spec(n, path);
  }

  // ---- appearance, shapes, objects -------------------------------------------------------

  void appearance(const YAML::Node& n, const std::string& path, Appearance& a) const {
    if (n["colour"]) a.rgb = colour(n["colour"], sub(path, "colour"));
    if (n["texture"]) {
      a.texture = texture(n["texture"], sub(path, "texture"));
      if (!n["colour"]) a.rgb = Vec3f::Ones();  // the texture's own colours
    }
    if (const YAML::Node t = n["texture_tile_m"]) {
      a.texture_tile_m = vec2(t, sub(path, "texture_tile_m"));
      if ((a.texture_tile_m.array() <= 0.0).any())
        fail(t, sub(path, "texture_tile_m"), "tile sizes must be > 0");
    }
  }

  static Pose yawed(const Vec3d& t, double yaw_deg) {
    Pose T = Pose::Identity();
    T.linear() = Eigen::AngleAxisd(yaw_deg * kDegToRad, Vec3d::UnitZ()).toRotationMatrix();
    T.translation() = t;
    return T;
  }

  void box(const YAML::Node& n, const std::string& path, PartSpec& p) const {
    expect_map(n, path, {"center", "size", "yaw_deg"});
    p.kind = ShapeKind::kBox;
    const Vec3d c = vec3(require(n, path, "center"), sub(path, "center"));
    const YAML::Node s = require(n, path, "size");
    p.size = vec3(s, sub(path, "size"));
    if ((p.size.array() <= 0.0).any())
      fail(s, sub(path, "size"), "box size must be > 0 in x, y and z (got " + fmt(p.size) + ")");
    p.T_W_P = yawed(c, n["yaw_deg"] ? number(n["yaw_deg"], sub(path, "yaw_deg")) : 0.0);
  }

  void quad(const YAML::Node& n, const std::string& path, PartSpec& p) const {
    expect_map(n, path, {"center", "size", "normal", "up"});
    p.kind = ShapeKind::kQuad;
    const Vec3d c = vec3(require(n, path, "center"), sub(path, "center"));
    const YAML::Node s = require(n, path, "size");
    const Eigen::Vector2d wh = vec2(s, sub(path, "size"));
    if ((wh.array() <= 0.0).any()) fail(s, sub(path, "size"), "quad width and height must be > 0");
    p.size = Vec3d(wh.x(), wh.y(), 0.0);
    const YAML::Node nn = require(n, path, "normal");
    Vec3d normal = vec3(nn, sub(path, "normal"));
    if (normal.norm() < 1e-9) fail(nn, sub(path, "normal"), "normal must not be zero");
    normal.normalize();
    Vec3d up = std::abs(normal.z()) > 0.999 ? Vec3d::UnitY() : Vec3d::UnitZ();
    if (n["up"]) up = vec3(n["up"], sub(path, "up"));
    const Vec3d y = up - up.dot(normal) * normal;
    if (y.norm() < 1e-6)
      fail(n["up"] ? n["up"] : nn, sub(path, "up"), "up must not be parallel to the normal");
    Pose T = Pose::Identity();
    T.linear().col(1) = y.normalized();
    T.linear().col(2) = normal;
    T.linear().col(0) = T.linear().col(1).cross(normal);  // right = up x normal
    T.translation() = c;
    p.T_W_P = T;
  }

  void cylinder(const YAML::Node& n, const std::string& path, PartSpec& p, bool sphere) const {
    if (sphere)
      expect_map(n, path, {"center", "radius", "segments"});
    else
      expect_map(n, path, {"center", "radius", "height", "segments"});
    p.kind = sphere ? ShapeKind::kSphere : ShapeKind::kCylinder;
    p.T_W_P = yawed(vec3(require(n, path, "center"), sub(path, "center")), 0.0);
    p.radius_m = positive(require(n, path, "radius"), sub(path, "radius"));
    if (!sphere) p.height_m = positive(require(n, path, "height"), sub(path, "height"));
    if (n["segments"]) p.segments = integer(n["segments"], sub(path, "segments"), 3, 256);
  }

  void mesh(const YAML::Node& n, const std::string& path, PartSpec& p) const {
    expect_map(n, path, {"file", "position", "yaw_deg", "scale", "up_axis"});
    p.kind = ShapeKind::kMesh;
    const YAML::Node file_node = require(n, path, "file");
    const fs::path f = existing_file(file_node, sub(path, "file"));
    const Vec3d t = n["position"] ? vec3(n["position"], sub(path, "position")) : Vec3d::Zero();
    const double scale = n["scale"] ? positive(n["scale"], sub(path, "scale")) : 1.0;
    bool y_up = false;
    if (const YAML::Node u = n["up_axis"]) {
      const std::string axis = string(u, sub(path, "up_axis"));
      if (axis != "z" && axis != "y")
        fail(u, sub(path, "up_axis"), "expected z or y (got '" + axis + "')");
      y_up = axis == "y";
    }
    p.T_W_P = yawed(t, n["yaw_deg"] ? number(n["yaw_deg"], sub(path, "yaw_deg")) : 0.0);

    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    config.mtl_search_path = f.parent_path().string();
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(f.string(), config))
      fail(file_node, sub(path, "file"), "cannot read OBJ '" + f.string() + "': " + reader.Error());
    const tinyobj::attrib_t& attrib = reader.GetAttrib();
    // OBJ indexes positions and texture coordinates separately; make one vertex per pair.
    std::map<std::pair<int, int>, uint32_t> index;
    bool all_uv = true;
    std::vector<std::pair<int, int>> corners;
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
      for (const tinyobj::index_t& i : shape.mesh.indices) {
        corners.emplace_back(i.vertex_index, i.texcoord_index);
        all_uv = all_uv && i.texcoord_index >= 0;
      }
    }
    const auto nv = static_cast<int>(attrib.vertices.size() / 3),
               nt = static_cast<int>(attrib.texcoords.size() / 2);
    for (std::size_t c = 0; c < corners.size(); ++c) {
      auto [vi, ti] = corners[c];
      if (!all_uv) ti = -1;
      if (vi < 0 || vi >= nv || ti >= nt)
        fail(file_node, sub(path, "file"),
             "OBJ '" + f.string() + "' has a face index out of range");
      const auto [it, inserted] =
          index.try_emplace({vi, ti}, static_cast<uint32_t>(p.mesh_vertices.size()));
      if (inserted) {
        const auto k = static_cast<std::size_t>(3 * vi);
        Vec3f v(attrib.vertices[k], attrib.vertices[k + 1], attrib.vertices[k + 2]);
        if (y_up) v = Vec3f(v.x(), -v.z(), v.y());
        p.mesh_vertices.push_back(static_cast<float>(scale) * v);
        if (ti >= 0)
          p.mesh_uv.emplace_back(attrib.texcoords[static_cast<std::size_t>(2 * ti)],
                                 attrib.texcoords[static_cast<std::size_t>(2 * ti + 1)]);
      }
      if (c % 3 == 0) p.mesh_triangles.push_back({0, 0, 0});
      p.mesh_triangles.back()[c % 3] = it->second;
    }
    if (p.mesh_triangles.empty())
      fail(file_node, sub(path, "file"), "OBJ '" + f.string() + "' has no faces");
  }

  /// A part: exactly one shape key plus appearance keys.
  PartSpec part(const YAML::Node& n, const std::string& path, const Appearance& inherited,
                const Pose& T_W_O, const std::vector<std::string>& extra_keys) const {
    std::vector<std::string> keys = {"box",  "quad",   "cylinder", "sphere",
                                     "mesh", "colour", "texture",  "texture_tile_m"};
    keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
    expect_map(n, path, keys);
    PartSpec p;
    p.appearance = inherited;
    appearance(n, path, p.appearance);
    int shapes = 0;
    for (const char* k : {"box", "quad", "cylinder", "sphere", "mesh"})
      shapes += n[k] ? 1 : 0;
    if (shapes != 1)
      fail(n, path,
           shapes == 0 ? "needs one shape: box, quad, cylinder, sphere or mesh (or 'parts')"
                       : "has more than one shape key; use 'parts' for several shapes");
    if (n["box"]) box(n["box"], sub(path, "box"), p);
    if (n["quad"]) quad(n["quad"], sub(path, "quad"), p);
    if (n["cylinder"]) cylinder(n["cylinder"], sub(path, "cylinder"), p, false);
    if (n["sphere"]) cylinder(n["sphere"], sub(path, "sphere"), p, true);
    if (n["mesh"]) mesh(n["mesh"], sub(path, "mesh"), p);
    p.T_W_P = T_W_O * p.T_W_P;
    if (const auto problem = sim::check_part(p)) fail(n, path, *problem);
    return p;
  }

  ObjectSpec object(const YAML::Node& n, const std::string& path, std::size_t index) const {
    if (!n.IsMap()) fail(n, path, "expected a map describing an object");
    ObjectSpec o;
    o.name = n["name"] ? string(n["name"], sub(path, "name")) : "object_" + std::to_string(index);
    if (n["salient"]) o.salient = boolean(n["salient"], sub(path, "salient"));
    if (const YAML::Node parts = n["parts"]) {
      expect_map(n, path,
                 {"name", "salient", "position", "yaw_deg", "colour", "texture", "texture_tile_m",
                  "parts"});
      Appearance base;
      appearance(n, path, base);
      const Pose T_W_O =
          yawed(n["position"] ? vec3(n["position"], sub(path, "position")) : Vec3d::Zero(),
                n["yaw_deg"] ? number(n["yaw_deg"], sub(path, "yaw_deg")) : 0.0);
      if (!parts.IsSequence() || parts.size() == 0)
        fail(parts, sub(path, "parts"), "expected a non-empty list of parts");
      for (std::size_t k = 0; k < parts.size(); ++k)
        o.parts.push_back(
            part(parts[k], sub(path, "parts") + "[" + std::to_string(k) + "]", base, T_W_O, {}));
    } else {
      for (const char* k : {"position", "yaw_deg"})
        if (n[k])
          fail(n[k], path,
               std::string("'") + k +
                   "' applies to objects with 'parts' only; give the shape's own center");
      o.parts.push_back(part(n, path, Appearance{}, Pose::Identity(), {"name", "salient"}));
    }
    return o;
  }

  // ---- the whole scene -------------------------------------------------------------------

  SceneSpec scene(const YAML::Node& root) {
    if (!root.IsDefined() || root.IsNull()) fail(YAML::Mark(), "", "the file is empty");
    expect_map(root, "", {"vsep_scene", "name", "bounds", "start", "textures", "objects"});
    const YAML::Node version = require(root, "", "vsep_scene");
    const int v = integer(version, "vsep_scene", 0, 1 << 20);
    if (v != kSceneFormatVersion)
      fail(version, "vsep_scene",
           "unsupported format version " + std::to_string(v) + " (this build reads " +
               std::to_string(kSceneFormatVersion) + ")");
    SceneSpec s;
    s.name = root["name"] ? string(root["name"], "name") : file().stem().string();

    const YAML::Node b = require(root, "", "bounds");
    expect_map(b, "bounds", {"min", "max"});
    s.bounds.min = vec3(require(b, "bounds", "min"), "bounds.min");
    s.bounds.max = vec3(require(b, "bounds", "max"), "bounds.max");
    if (!s.bounds.valid()) fail(b, "bounds", "max must be greater than min in x, y and z");

    const YAML::Node st = require(root, "", "start");
    expect_map(st, "start", {"position", "yaw_deg"});
    s.start.position = vec3(require(st, "start", "position"), "start.position");
    s.start.yaw_rad =
        wrap_angle((st["yaw_deg"] ? number(st["yaw_deg"], "start.yaw_deg") : 0.0) * kDegToRad);

    if (const YAML::Node t = root["textures"]) {
      if (!t.IsMap()) fail(t, "textures", "expected a map from texture names to textures");
      std::set<std::string> seen;
      for (auto it = t.begin(); it != t.end(); ++it) {
        const YAML::Node key = it->first, value = it->second;
        const std::string name = string(key, "textures");
        if (!seen.insert(name).second)
          fail(key, "textures", "duplicate texture name '" + name + "'");
        textures_[name] = texture_spec(value, "textures." + name);
      }
    }

    const YAML::Node objects = require(root, "", "objects");
    if (!objects.IsSequence()) fail(objects, "objects", "expected a list of objects");
    std::vector<YAML::Mark> marks;
    std::set<std::string> names;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const std::string path = "objects[" + std::to_string(i) + "]";
      ObjectSpec o = object(objects[i], path, i);
      if (!names.insert(o.name).second)
        fail(objects[i], path, "duplicate object name '" + o.name + "'");
      const Aabb box = sim::object_bounds(o);
      const Aabb allowed = s.bounds.expanded(sim::kBoundsSlack_m);
      if (!allowed.contains(box.min) || !allowed.contains(box.max))
        fail(objects[i], path + " '" + o.name + "'",
             "lies outside the bounds: it spans " + fmt(box.min) + " to " + fmt(box.max) +
                 ", more than " + number_text(sim::kBoundsSlack_m) + " m beyond the bounds " +
                 fmt(s.bounds.min) + " to " + fmt(s.bounds.max));
      s.objects.push_back(std::move(o));
      marks.push_back(objects[i].Mark());
    }

    const Aabb robot = sim::box_at(s.start.position);
    if (!s.bounds.contains(robot.min) || !s.bounds.contains(robot.max))
      fail(st, "start",
           "the robot's collision box (0.85 x 0.85 x 0.25 m) at " + fmt(s.start.position) +
               " is not inside the bounds");
    if (const auto hit = sim::first_colliding_object(s.objects, robot))
      fail(st, "start",
           "the robot's collision box (0.85 x 0.85 x 0.25 m) at " + fmt(s.start.position) +
               " collides with object '" + s.objects[*hit].name + "' (line " +
               std::to_string(marks[*hit].line + 1) + ")");
    return s;
  }

 private:
  fs::path dir_;
  std::map<std::string, cv::Mat> textures_;
};

}  // namespace

sim::SceneSpec parse_scene(const std::string& yaml_text, const std::filesystem::path& file) {
  Parser parser(file);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    parser.fail(e.mark, "", "YAML syntax error: " + e.msg);
  }
  try {
    return parser.scene(root);
  } catch (const YAML::Exception& e) {  // should not happen: every access is checked
    parser.fail(e.mark, "", e.msg);
  }
}

sim::SceneSpec load_scene(const std::filesystem::path& file) {
  return parse_scene(read_whole_file_as<SceneFileError>(file, " (the scene file)"), file);
}

}  // namespace vsep::io
