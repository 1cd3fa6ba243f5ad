#include "vsep/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vsep::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// Mesh under construction in the part frame; transformed to the world at the end.
struct Builder {
  std::vector<Vec3d> p;
  std::vector<Vec2f> uv;
  std::vector<std::array<uint32_t, 3>> tri;

  uint32_t add(const Vec3d& x, double u, double v) {
    p.push_back(x);
    uv.emplace_back(static_cast<float>(u), static_cast<float>(v));
    return static_cast<uint32_t>(p.size() - 1);
  }
  void quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {  // a b c d counter-clockwise
    tri.push_back({a, b, c});
    tri.push_back({a, c, d});
  }
};

/// uv of a point at (s, t) metres from a face's bottom-left corner on a face of size (w, h).
Eigen::Vector2d face_uv(double s, double t, double w, double h, const Appearance& a) {
  if (a.texture_tile_m.x() > 0.0 && a.texture_tile_m.y() > 0.0)
    return {s / a.texture_tile_m.x(), t / a.texture_tile_m.y()};
  return {s / w, t / h};
}

/// A rectangle centred at c with right axis r (half width hr) and up axis w (half height hw);
/// r x w is the outward normal, so the texture reads upright from outside.
void add_face(Builder& b, const Vec3d& c, const Vec3d& r, double hr, const Vec3d& w, double hw,
              const Appearance& a) {
  const double W = 2 * hr, H = 2 * hw;
  auto corner = [&](double sr, double sw) {
    const Eigen::Vector2d t = face_uv((sr + 1) * hr, (sw + 1) * hw, W, H, a);
    return b.add(c + sr * hr * r + sw * hw * w, t.x(), t.y());
  };
  const uint32_t i0 = corner(-1, -1), i1 = corner(1, -1), i2 = corner(1, 1), i3 = corner(-1, 1);
  b.quad(i0, i1, i2, i3);
}

void build_box(Builder& b, const PartSpec& s) {
  const Vec3d h = 0.5 * s.size;
  const Vec3d X = Vec3d::UnitX(), Y = Vec3d::UnitY(), Z = Vec3d::UnitZ();
  // Side faces: up = z, right = z x n. Top: right = x, up = y. Bottom: right = -x, up = y.
  add_face(b, h.x() * X, Y, h.y(), Z, h.z(), s.appearance);
  add_face(b, -h.x() * X, -Y, h.y(), Z, h.z(), s.appearance);
  add_face(b, h.y() * Y, -X, h.x(), Z, h.z(), s.appearance);
  add_face(b, -h.y() * Y, X, h.x(), Z, h.z(), s.appearance);
  add_face(b, h.z() * Z, X, h.x(), Y, h.y(), s.appearance);
  add_face(b, -h.z() * Z, -X, h.x(), Y, h.y(), s.appearance);
}

void build_quad(Builder& b, const PartSpec& s) {
  add_face(b, Vec3d::Zero(), Vec3d::UnitX(), 0.5 * s.size.x(), Vec3d::UnitY(), 0.5 * s.size.y(),
           s.appearance);
}

bool tiled(const Appearance& a) {
  return a.texture_tile_m.x() > 0.0 && a.texture_tile_m.y() > 0.0;
}

void build_cylinder(Builder& b, const PartSpec& s) {
  const int n = s.segments;
  const double r = s.radius_m, hh = 0.5 * s.height_m;
  const bool tile = tiled(s.appearance);
  const double circumference = kTwoPi * r;
  // Side: u grows with the angle, which is to the right seen from outside.
  std::vector<uint32_t> lo, hi;
  for (int i = 0; i <= n; ++i) {
    const double th = kTwoPi * i / n;
    const Vec3d d(std::cos(th), std::sin(th), 0.0);
    const double u =
        tile ? circumference * i / n / s.appearance.texture_tile_m.x() : static_cast<double>(i) / n;
    const double v1 = tile ? s.height_m / s.appearance.texture_tile_m.y() : 1.0;
    lo.push_back(b.add(r * d - hh * Vec3d::UnitZ(), u, 0.0));
    hi.push_back(b.add(r * d + hh * Vec3d::UnitZ(), u, v1));
  }
  for (int i = 0; i < n; ++i)
    b.quad(lo[i], lo[i + 1], hi[i + 1], hi[i]);
  // Caps: planar uv, upright seen from outside (the bottom one mirrored in x).
  for (const double side : {1.0, -1.0}) {
    auto cap_uv = [&](double x, double y) -> Eigen::Vector2d {
      if (tile)
        return {side * x / s.appearance.texture_tile_m.x(), y / s.appearance.texture_tile_m.y()};
      return {0.5 + side * x / (2 * r), 0.5 + y / (2 * r)};
    };
    const Eigen::Vector2d c0 = cap_uv(0, 0);
    const uint32_t centre = b.add(side * hh * Vec3d::UnitZ(), c0.x(), c0.y());
    std::vector<uint32_t> ring;
    for (int i = 0; i <= n; ++i) {
      const double th = kTwoPi * i / n;
      const double x = r * std::cos(th), y = r * std::sin(th);
      const Eigen::Vector2d t = cap_uv(x, y);
      ring.push_back(b.add(Vec3d(x, y, side * hh), t.x(), t.y()));
    }
    for (int i = 0; i < n; ++i)
      b.tri.push_back({centre, ring[i], ring[i + 1]});
  }
}

void build_sphere(Builder& b, const PartSpec& s) {
  const int n = s.segments, rings = std::max(2, s.segments / 2);
  const double r = s.radius_m;
  std::vector<std::vector<uint32_t>> grid(static_cast<std::size_t>(rings + 1));
  for (int j = 0; j <= rings; ++j) {
    const double phi = std::numbers::pi * j / rings;  // 0 at the bottom pole
    for (int i = 0; i <= n; ++i) {
      const double th = kTwoPi * i / n;
      const Vec3d p(r * std::sin(phi) * std::cos(th), r * std::sin(phi) * std::sin(th),
                    -r * std::cos(phi));
      grid[static_cast<std::size_t>(j)].push_back(
          b.add(p, static_cast<double>(i) / n, static_cast<double>(j) / rings));
    }
  }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < n; ++i) {
      const auto& g0 = grid[static_cast<std::size_t>(j)];
      const auto& g1 = grid[static_cast<std::size_t>(j + 1)];
      if (j > 0) b.tri.push_back({g0[i], g0[i + 1], g1[i + 1]});
      if (j < rings - 1) b.tri.push_back({g0[i], g1[i + 1], g1[i]});
    }
}

std::string describe(const char* what, double value) {
  return std::string(what) + " (got " + std::to_string(value) + ")";
}

// ---- triangle / box overlap: separating axis test (Akenine-Moeller 2001) ----------------

bool axis_separates(const Vec3d& axis, const Vec3d& v0, const Vec3d& v1, const Vec3d& v2,
                    const Vec3d& h) {
  const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
  const double r =
      h.x() * std::abs(axis.x()) + h.y() * std::abs(axis.y()) + h.z() * std::abs(axis.z());
  return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
}

bool triangle_overlaps_box(Vec3d v0, Vec3d v1, Vec3d v2, const Vec3d& centre, const Vec3d& h) {
  v0 -= centre;
  v1 -= centre;
  v2 -= centre;
  const std::array<Vec3d, 3> e = {v1 - v0, v2 - v1, v0 - v2};
  for (int a = 0; a < 3; ++a) {  // box face normals
    if (std::min({v0[a], v1[a], v2[a]}) > h[a] || std::max({v0[a], v1[a], v2[a]}) < -h[a])
      return false;
  }
  const Vec3d n = e[0].cross(e[1]);  // triangle normal
  if (n.squaredNorm() > 0.0 && axis_separates(n, v0, v1, v2, h)) return false;
  for (const Vec3d& edge : e)  // 9 edge cross products
    for (int a = 0; a < 3; ++a) {
      const Vec3d axis = Vec3d::Unit(a).cross(edge);
      if (axis.squaredNorm() > 1e-24 && axis_separates(axis, v0, v1, v2, h)) return false;
    }
  return true;
}

/// Whether a triangle of the mesh meets the box of centre c and half-size h.
bool mesh_meets_box(const WorldMesh& m, const Vec3d& c, const Vec3d& h) {
  for (const auto& t : m.triangles)
    if (triangle_overlaps_box(m.vertices_W[t[0]].cast<double>(), m.vertices_W[t[1]].cast<double>(),
                              m.vertices_W[t[2]].cast<double>(), c, h))
      return true;
  return false;
}

[[nodiscard]] bool boxes_overlap(const Aabb& a, const Aabb& b) {
  return !((a.max.array() < b.min.array()).any() || (a.min.array() > b.max.array()).any());
}

bool solid_contains(const PartSpec& s, const Vec3d& p_W) {
  const Vec3d p = s.T_W_P.inverse() * p_W;
  switch (s.kind) {
    case ShapeKind::kBox:
      return (p.cwiseAbs().array() < 0.5 * s.size.array()).all();
    case ShapeKind::kCylinder:
      return p.head<2>().squaredNorm() < s.radius_m * s.radius_m &&
             std::abs(p.z()) < 0.5 * s.height_m;
    case ShapeKind::kSphere:
      return p.squaredNorm() < s.radius_m * s.radius_m;
    default:
      return false;
  }
}

}  // namespace

const char* to_string(ShapeKind k) {
  switch (k) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kQuad:
      return "quad";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kMesh:
      return "mesh";
  }
  return "?";
}

std::optional<std::string> check_part(const PartSpec& s) {
  if (!s.T_W_P.matrix().allFinite()) return "the pose is not finite";
  const Appearance& a = s.appearance;
  if (!a.rgb.allFinite() || (a.rgb.array() < 0.0f).any() || (a.rgb.array() > 1.0f).any())
    return "colour components must be in [0, 1]";
  if (!a.texture.empty() && a.texture.type() != CV_8UC3)
    return "the texture must be an 8-bit colour image";
  if (!a.texture_tile_m.allFinite() || (a.texture_tile_m.array() < 0.0).any())
    return "texture_tile_m must be finite and >= 0";
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  switch (s.kind) {
    case ShapeKind::kBox:
      for (int i = 0; i < 3; ++i)
        if (!positive(s.size[i]))
          return describe("box size must be finite and > 0 in x, y and z", s.size[i]);
      break;
    case ShapeKind::kQuad:
      for (int i = 0; i < 2; ++i)
        if (!positive(s.size[i])) return describe("quad size must be finite and > 0", s.size[i]);
      break;
    case ShapeKind::kCylinder:
      if (!positive(s.radius_m))
        return describe("cylinder radius must be finite and > 0", s.radius_m);
      if (!positive(s.height_m))
        return describe("cylinder height must be finite and > 0", s.height_m);
      [[fallthrough]];
    case ShapeKind::kSphere:
      if (!positive(s.radius_m))
        return describe("sphere radius must be finite and > 0", s.radius_m);
      if (s.segments < 3 || s.segments > 256)
        return describe("segments must be in [3, 256]", s.segments);
      break;
    case ShapeKind::kMesh: {
      if (s.mesh_triangles.empty()) return "the mesh has no triangles";
      for (const Vec3f& v : s.mesh_vertices)
        if (!v.allFinite()) return "the mesh has a non-finite vertex";
      if (!s.mesh_uv.empty() && s.mesh_uv.size() != s.mesh_vertices.size())
        return "the mesh has texture coordinates for some vertices only";
      if (!a.texture.empty() && s.mesh_uv.empty())
        return "a textured mesh needs texture coordinates (vt)";
      double area = 0.0;
      for (const auto& t : s.mesh_triangles) {
        for (const uint32_t i : t)
          if (i >= s.mesh_vertices.size()) return "the mesh has a vertex index out of range";
        const Vec3d p0 = s.mesh_vertices[t[0]].cast<double>();
        area += (s.mesh_vertices[t[1]].cast<double>() - p0)
                    .cross(s.mesh_vertices[t[2]].cast<double>() - p0)
                    .norm();
      }
      if (!(area > 0.0)) return "the mesh is degenerate (zero surface area)";
      break;
    }
  }
  return std::nullopt;
}

WorldMesh tessellate(const PartSpec& s, uint32_t object_id) {
  Builder b;
  switch (s.kind) {
    case ShapeKind::kBox:
      build_box(b, s);
      break;
    case ShapeKind::kQuad:
      build_quad(b, s);
      break;
    case ShapeKind::kCylinder:
      build_cylinder(b, s);
      break;
    case ShapeKind::kSphere:
      build_sphere(b, s);
      break;
    case ShapeKind::kMesh:
      for (const Vec3f& v : s.mesh_vertices)
        b.p.push_back(v.cast<double>());
      b.uv = s.mesh_uv;
      b.tri = s.mesh_triangles;
      break;
  }
  WorldMesh m;
  m.vertices_W.reserve(b.p.size());
  for (const Vec3d& p : b.p)
    m.vertices_W.push_back((s.T_W_P * p).cast<float>());
  m.triangles = std::move(b.tri);
  m.material.rgb = s.appearance.rgb;
  if (!s.appearance.texture.empty()) {
    m.uv = std::move(b.uv);
    m.material.texture = s.appearance.texture;
    m.material.repeat = tiled(s.appearance);
  }
  m.object_id = object_id;
  return m;
}

Aabb part_bounds(const PartSpec& part) {
  const WorldMesh m = tessellate(part, 0);
  Aabb box{Vec3d::Constant(INFINITY), Vec3d::Constant(-INFINITY)};
  for (const Vec3f& v : m.vertices_W) {
    box.min = box.min.cwiseMin(v.cast<double>());
    box.max = box.max.cwiseMax(v.cast<double>());
  }
  return box;
}

Aabb object_bounds(const ObjectSpec& object) {
  Aabb box{Vec3d::Constant(INFINITY), Vec3d::Constant(-INFINITY)};
  for (const PartSpec& p : object.parts) {
    const Aabb b = part_bounds(p);
    box.min = box.min.cwiseMin(b.min);
    box.max = box.max.cwiseMax(b.max);
  }
  return box;
}

bool part_collides(const PartSpec& part, const Aabb& box_W) {
  if (solid_contains(part, box_W.center())) return true;
  return mesh_meets_box(tessellate(part, 0), box_W.center(), 0.5 * box_W.size());
}

std::optional<std::size_t> first_colliding_object(std::span<const ObjectSpec> objects,
                                                  const Aabb& box_W) {
  for (std::size_t i = 0; i < objects.size(); ++i)
    for (const PartSpec& p : objects[i].parts)
      if (part_collides(p, box_W)) return i;
  return std::nullopt;
}

namespace {

std::vector<WorldMesh> build_meshes(const SceneSpec& spec) {
  if (!spec.bounds.valid())
    throw std::invalid_argument("World: the bounds are not a valid box (min < max, finite)");
  std::vector<WorldMesh> meshes;
  for (std::size_t i = 0; i < spec.objects.size(); ++i) {
    const ObjectSpec& o = spec.objects[i];
    if (o.parts.empty()) throw std::invalid_argument("World: object '" + o.name + "' has no parts");
    for (std::size_t k = 0; k < o.parts.size(); ++k) {
      if (const auto problem = check_part(o.parts[k]))
        throw std::invalid_argument("World: object '" + o.name + "' part " + std::to_string(k) +
                                    ": " + *problem);
      meshes.push_back(tessellate(o.parts[k], static_cast<uint32_t>(i)));
    }
  }
  return meshes;
}

}  // namespace

World::World(SceneSpec spec) : spec_(std::move(spec)), scene_(build_meshes(spec_)) {
  object_bounds_.reserve(spec_.objects.size());
  for (std::size_t i = 0; i < spec_.objects.size(); ++i) {
    object_bounds_.push_back(sim::object_bounds(spec_.objects[i]));
    if (spec_.objects[i].salient) salient_.push_back(static_cast<uint32_t>(i));
    for (std::size_t k = 0; k < spec_.objects[i].parts.size(); ++k)
      mesh_part_.emplace_back(i, k);
  }
  for (const WorldMesh& m : scene_.meshes()) {
    Aabb b{Vec3d::Constant(INFINITY), Vec3d::Constant(-INFINITY)};
    for (const Vec3f& v : m.vertices_W) {
      b.min = b.min.cwiseMin(v.cast<double>());
      b.max = b.max.cwiseMax(v.cast<double>());
    }
    mesh_bounds_.push_back(b);
  }
}

std::optional<std::size_t> World::colliding_object(const Aabb& box_W) const {
  const Vec3d c = box_W.center(), h = 0.5 * box_W.size();
  for (std::size_t j = 0; j < scene_.num_meshes(); ++j) {
    if (!boxes_overlap(mesh_bounds_[j], box_W)) continue;
    const auto [object, part] = mesh_part_[j];
    if (solid_contains(spec_.objects[object].parts[part], c) ||
        mesh_meets_box(scene_.mesh(j), c, h))
      return object;
  }
  return std::nullopt;
}

bool World::inside_solid(const Aabb& box_W) const {
  const Vec3d c = box_W.center(), h = 0.5 * box_W.size();
  bool inside = false;
  for (std::size_t j = 0; j < scene_.num_meshes(); ++j) {
    if (!boxes_overlap(mesh_bounds_[j], box_W)) continue;
    if (mesh_meets_box(scene_.mesh(j), c, h)) return false;
    // (A cylinder's or a sphere's mesh lies inside the exact shape, by a sliver thinner than
    // the voxels the estimate asks about: such a box meets the mesh, so it is not inside.)
    const auto [object, part] = mesh_part_[j];
    inside = inside || solid_contains(spec_.objects[object].parts[part], c);
  }
  return inside;
}

bool World::is_free(const Vec3d& p, const Vec3d& box_size) const {
  const Aabb box = box_at(p, box_size);
  if (!spec_.bounds.contains(box.min) || !spec_.bounds.contains(box.max)) return false;
  return !colliding_object(box).has_value();
}

std::optional<Vec3d> World::first_collision(const Vec3d& a, const Vec3d& b, const Vec3d& box_size,
                                            double step_m, bool skip_a) const {
  if (!a.allFinite() || !b.allFinite() || !(step_m > 0.0)) return a;  // nothing to fly
  // At most 10^7 steps (200 km at 2 cm): a bound, so that the count fits an int.
  const int n = static_cast<int>(std::clamp(std::ceil((b - a).norm() / step_m), 1.0, 1e7));
  for (int k = skip_a ? 1 : 0; k <= n; ++k) {
    const Vec3d q = a + (b - a) * (static_cast<double>(k) / n);
    if (!is_free(q, box_size)) return q;
  }
  return std::nullopt;
}

}  // namespace vsep::sim
