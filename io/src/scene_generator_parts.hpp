#pragma once
// What the room and the warehouse generators (io/scene_generator.hpp) share: the layout's
// rectangles and poster faces, the scene text writer (numbers locale-free, to the
// millimetre), colours drawn from the generator's Rng, and the shell, its textures and a
// fire extinguisher as scene text. Internal to io/src; the same draws in the same order give
// the same text, which the generators' outputs depend on.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <locale>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "vsep/engine/planner/sampling.hpp"

namespace vsep::io::gen {

/// An axis-aligned rectangle in the generator's (u, v) frame.
struct Rect {
  double u0, v0, u1, v1;
  [[nodiscard]] bool overlaps(const Rect& o, double gap) const {
    return u0 < o.u1 + gap && o.u0 < u1 + gap && v0 < o.v1 + gap && o.v0 < v1 + gap;
  }
};

/// A face that can carry posters or signs: the line v = `at` (u along it) or u = `at` (v along
/// it), facing `normal_sign` along the other axis, over [lo, hi], up to z_max.
struct Face {
  bool along_u;  // the face runs along u (a wall of constant v)
  double at;     // its v (along_u) or u coordinate
  double lo, hi;
  int normal_sign;
  std::vector<std::pair<double, double>> taken;  // intervals already holding posters
  double z_max = std::numeric_limits<double>::infinity();

  /// Whether a poster `width` wide centred at `c` along the face keeps 0.2 m from the posters
  /// on it and its footprint (0.5-5 cm in front of the face) meets no solid: not across a
  /// wall that meets this face, nor behind something standing against it.
  [[nodiscard]] bool free_for(double c, double width, const std::vector<Rect>& solid) const {
    for (const auto& [a, b] : taken)
      if (!(c + width / 2 + 0.2 < a || c - width / 2 - 0.2 > b)) return false;
    const double n0 = at + 0.005 * normal_sign, n1 = at + 0.05 * normal_sign;
    const Rect footprint =
        along_u ? Rect{c - width / 2, std::min(n0, n1), c + width / 2, std::max(n0, n1)}
                : Rect{std::min(n0, n1), c - width / 2, std::max(n0, n1), c + width / 2};
    for (const Rect& s : solid)
      if (footprint.overlaps(s, 0.0)) return false;
    return true;
  }
};

class Writer {
 public:
  Writer(bool swap, double H) : swap_(swap), H_(H) {}

  std::string xy(double u, double v) const {
    return swap_ ? num(v) + ", " + num(u) : num(u) + ", " + num(v);
  }
  std::string box(const Rect& r, double z0, double z1) const {
    const double du = r.u1 - r.u0, dv = r.v1 - r.v0;
    return "box: {center: [" + xy(0.5 * (r.u0 + r.u1), 0.5 * (r.v0 + r.v1)) + ", " +
           num(0.5 * (z0 + z1)) + "], size: [" +
           (swap_ ? num(dv) + ", " + num(du) : num(du) + ", " + num(dv)) + ", " + num(z1 - z0) +
           "]}";
  }
  /// A direction in (u, v) as world [x, y, 0].
  std::string dir(double du, double dv) const {
    std::string s("[");  // appended, not concatenated: GCC 12's -Wrestrict false positive
    s.append(xy(du, dv)).append(", 0]");
    return s;
  }
  /// x to the millimetre, the same on every machine and in every locale.
  static std::string num(double x) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, std::abs(x) < 5e-4 ? 0.0 : x,
                                 std::chars_format::fixed, 3);
    return std::string(buf, r.ptr);
  }
  double height() const { return H_; }

 private:
  bool swap_;
  double H_;
};

inline std::string colour_hex(double r, double g, double b) {
  char buf[16];
  auto c = [](double x) { return static_cast<int>(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
  std::snprintf(buf, sizeof buf, "\"#%02x%02x%02x\"", c(r), c(g), c(b));
  return buf;
}

/// A saturated colour (salient furniture, clothing): hue uniform, high saturation and value.
inline std::string vivid_colour(Rng& rng) {
  const double h = rng.uniform(0.0, 6.0), s = rng.uniform(0.75, 1.0), v = rng.uniform(0.7, 0.95);
  const double c = v * s, x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  return colour_hex(r + m, g + m, b + m);
}

/// A dull colour (walls, clutter): grey-brown, low saturation.
inline std::string dull_colour(Rng& rng, double lo, double hi) {
  const double v = rng.uniform(lo, hi), tint = rng.uniform(-0.04, 0.04);
  return colour_hex(v + tint, v, v - tint);
}

inline int uniform_int(Rng& rng, int lo, int hi) {  // [lo, hi]
  return lo + static_cast<int>(rng.next() % static_cast<uint64_t>(hi - lo + 1));
}

/// The shell, just outside the bounds [0, W] x [0, D] x [0, H]: floor, ceiling, four walls.
inline std::string shell_objects(double W, double D, double H) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  auto shell = [&](const std::string& name, double cx, double cy, double cz, double sx, double sy,
                   double sz, const char* tex, double tile) {
    s << "  - {name: " << name << ", box: {center: [" << Writer::num(cx) << ", " << Writer::num(cy)
      << ", " << Writer::num(cz) << "], size: [" << Writer::num(sx) << ", " << Writer::num(sy)
      << ", " << Writer::num(sz) << "]}, texture: " << tex << ", texture_tile_m: [" << tile << ", "
      << tile << "]}\n";
  };
  shell("floor", W / 2, D / 2, -0.05, W + 0.2, D + 0.2, 0.1, "floor", 1.0);
  shell("ceiling", W / 2, D / 2, H + 0.05, W + 0.2, D + 0.2, 0.1, "ceiling", 2.0);
  shell("wall_south", W / 2, -0.05, H / 2, W + 0.2, 0.1, H, "wall", 1.5);
  shell("wall_north", W / 2, D + 0.05, H / 2, W + 0.2, 0.1, H, "wall", 1.5);
  shell("wall_west", -0.05, D / 2, H / 2, 0.1, D, H, "wall", 1.5);
  shell("wall_east", W + 0.05, D / 2, H / 2, 0.1, D, H, "wall", 1.5);
  return s.str();
}

/// The textures of the shell ("textures:" and the wall, floor and ceiling lines), drawn from
/// rng in that order.
inline std::string shell_textures(Rng& rng) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  s << "textures:\n  wall: {pattern: noise, colour: " << dull_colour(rng, 0.78, 0.9)
    << ", amplitude: 0.05, feature_px: 24, size_px: [128, 128], seed: " << rng.next() % 1000
    << "}\n  floor: {pattern: noise, colour: " << dull_colour(rng, 0.55, 0.7)
    << ", amplitude: 0.07, feature_px: 12, size_px: [128, 128], seed: " << rng.next() % 1000
    << "}\n  ceiling: {pattern: noise, colour: " << dull_colour(rng, 0.85, 0.92)
    << ", amplitude: 0.03, feature_px: 32, size_px: [64, 64], seed: " << rng.next() % 1000 << "}\n";
  return s.str();
}

/// A fire extinguisher standing at (u, v): a red body and a black valve.
inline std::string extinguisher(const Writer& w, double u, double v) {
  return "    salient: true\n    parts:\n      - {cylinder: {center: [" + w.xy(u, v) +
         ", 0.300], radius: 0.09, height: 0.6}, colour: " + colour_hex(0.82, 0.06, 0.06) +
         "}\n      - {cylinder: {center: [" + w.xy(u, v) +
         ", 0.640], radius: 0.03, height: 0.08}, colour: " + colour_hex(0.08, 0.08, 0.08) + "}\n";
}

}  // namespace vsep::io::gen
