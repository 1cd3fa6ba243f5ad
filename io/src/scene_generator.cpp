#include "vsep/io/scene_generator.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <locale>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "vsep/engine/planner/sampling.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/sim/world.hpp"

namespace vsep::io {
namespace {
constexpr double kWallThickness = 0.15;  // interior walls, m
}  // namespace

void SceneGeneratorOptions::validate() const {
  auto shortest = [](double x) {  // "2", "10.5": the shortest text that reads back as x
    char buf[32];
    return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
  };
  auto range = [&](const char* name, const std::array<double, 2>& r, double lo, double hi) {
    if (!(std::isfinite(r[0]) && std::isfinite(r[1]) && r[0] <= r[1] && r[0] >= lo && r[1] <= hi))
      throw std::invalid_argument(std::string(name) + ": need " + shortest(lo) +
                                  " <= min <= max <= " + shortest(hi) + " (m)");
  };
  range("corridor_width_m", corridor_width_m, 1.7, 6.0);
  range("door_width_m", door_width_m, 1.7, 4.0);
  range("height_m", height_m, 2.0, 10.0);  // people and cabinets stand up to 2 m
  // The narrowest room holds a door with 0.3 m of wall each side.
  const double room_min = std::max(3.0, door_width_m[1] + 0.6 + 2 * kWallThickness);
  range("length_m", length_m, std::max(4.0, room_min), 200.0);
  // One side of rooms: a door with 0.3 m of wall each side along the partition walls.
  range("width_m", width_m, corridor_width_m[1] + kWallThickness + room_min, 200.0);
  if (!(door_clearance_m >= 0.0 && door_clearance_m <= 5.0))
    throw std::invalid_argument("door_clearance_m: need 0 <= door_clearance_m <= 5");
  if (!(clutter_gap_m >= 0.0 && clutter_gap_m <= 5.0))
    throw std::invalid_argument("clutter_gap_m: need 0 <= clutter_gap_m <= 5");
  if (!(start_margin_m >= 0.0 && start_margin_m <= 2.0))
    throw std::invalid_argument("start_margin_m: need 0 <= start_margin_m <= 2");
  if (clutter_per_room[0] < 0 || clutter_per_room[0] > clutter_per_room[1] ||
      clutter_per_room[1] > 20)
    throw std::invalid_argument("clutter_per_room: need 0 <= min <= max <= 20");
  if (salient_objects[0] < 0 || salient_objects[0] > salient_objects[1] || salient_objects[1] > 50)
    throw std::invalid_argument("salient_objects: need 0 <= min <= max <= 50");
}

namespace {

/// An axis-aligned rectangle in the generator's (u, v) frame.
struct Rect {
  double u0, v0, u1, v1;
  [[nodiscard]] bool overlaps(const Rect& o, double gap) const {
    return u0 < o.u1 + gap && o.u0 < u1 + gap && v0 < o.v1 + gap && o.v0 < v1 + gap;
  }
};

/// A wall face that can carry posters: the line v = `v` (u along it) or u = `u` (v along it),
/// facing `normal_sign` along the other axis, over [lo, hi].
struct Face {
  bool along_u;  // the face runs along u (a wall of constant v)
  double at;     // its v (along_u) or u coordinate
  double lo, hi;
  int normal_sign;
  std::vector<std::pair<double, double>> taken;  // intervals already holding posters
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

std::string colour_hex(double r, double g, double b) {
  char buf[16];
  auto c = [](double x) { return static_cast<int>(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
  std::snprintf(buf, sizeof buf, "\"#%02x%02x%02x\"", c(r), c(g), c(b));
  return buf;
}

/// A saturated colour (salient furniture, clothing): hue uniform, high saturation and value.
std::string vivid_colour(Rng& rng) {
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
std::string dull_colour(Rng& rng, double lo, double hi) {
  const double v = rng.uniform(lo, hi), tint = rng.uniform(-0.04, 0.04);
  return colour_hex(v + tint, v, v - tint);
}

int uniform_int(Rng& rng, int lo, int hi) {  // [lo, hi]
  return lo + static_cast<int>(rng.next() % static_cast<uint64_t>(hi - lo + 1));
}

/// The shell, just outside the bounds [0, W] x [0, D] x [0, H]: floor, ceiling, four walls.
std::string shell_objects(double W, double D, double H) {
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
std::string shell_textures(Rng& rng) {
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
std::string extinguisher(const Writer& w, double u, double v) {
  return "    salient: true\n    parts:\n      - {cylinder: {center: [" + w.xy(u, v) +
         ", 0.300], radius: 0.09, height: 0.6}, colour: " + colour_hex(0.82, 0.06, 0.06) +
         "}\n      - {cylinder: {center: [" + w.xy(u, v) +
         ", 0.640], radius: 0.03, height: 0.08}, colour: " + colour_hex(0.08, 0.08, 0.08) + "}\n";
}

/// The options as the arguments of vsep generate-scene (all of them, so the line repeats the
/// scene even when some were not the defaults).
std::string options_line(const SceneGeneratorOptions& o) {
  auto pair = [](const std::array<double, 2>& r) {
    return Writer::num(r[0]) + "," + Writer::num(r[1]);
  };
  std::string s = "--seed " + std::to_string(o.seed) + " --length " + pair(o.length_m) +
                  " --width " + pair(o.width_m) + " --height " + pair(o.height_m) + " --salient " +
                  std::to_string(o.salient_objects[0]) + "," +
                  std::to_string(o.salient_objects[1]) + " --clutter " +
                  std::to_string(o.clutter_per_room[0]) + "," +
                  std::to_string(o.clutter_per_room[1]);
  const SceneGeneratorOptions d;
  if (o.corridor_width_m != d.corridor_width_m || o.door_width_m != d.door_width_m ||
      o.door_clearance_m != d.door_clearance_m || o.clutter_gap_m != d.clutter_gap_m ||
      o.start_margin_m != d.start_margin_m)
    s += " (and corridor " + pair(o.corridor_width_m) + ", doors " + pair(o.door_width_m) +
         ", door clearance " + Writer::num(o.door_clearance_m) + ", clutter gap " +
         Writer::num(o.clutter_gap_m) + ", start margin " + Writer::num(o.start_margin_m) +
         " m: library options)";
  return s;
}

struct Generated {
  std::ostringstream objects;
  std::vector<Rect> floor_objects;  // footprints of everything standing on the floor
  std::vector<Rect> keep_out;       // corridor and door zones
  std::vector<Rect> solid;          // walls and floor objects, for the start's check
  int count = 0;
};

}  // namespace

std::string generate_scene_yaml(const SceneGeneratorOptions& o) {
  o.validate();
  Rng rng(o.seed * 0x9E3779B97F4A7C15ull + 0x5CE2Eull);
  const double L = rng.uniform(o.length_m[0], o.length_m[1]);
  const double Dv = rng.uniform(o.width_m[0], o.width_m[1]);
  const double H = rng.uniform(o.height_m[0], o.height_m[1]);
  const bool swap = rng.uniform() < 0.5;  // the corridor along y instead of x
  const Writer w(swap, H);
  const double wc = rng.uniform(o.corridor_width_m[0], o.corridor_width_m[1]);
  const double t = kWallThickness;

  Generated g;
  g.objects.imbue(std::locale::classic());
  auto object = [&](const std::string& name, const std::string& body) {
    g.objects << "  - name: " << name << "\n" << body;
    ++g.count;
  };
  std::vector<Face> faces;
  std::vector<Rect> rooms;

  // The shell, just outside the bounds.
  const double W = swap ? Dv : L, D = swap ? L : Dv;
  {
    g.objects << shell_objects(W, D, H);
    g.count += 6;
    faces.push_back({true, 0.0, 0.0, L, +1, {}});
    faces.push_back({true, Dv, 0.0, L, -1, {}});
    faces.push_back({false, 0.0, 0.0, Dv, +1, {}});
    faces.push_back({false, L, 0.0, Dv, -1, {}});
  }

  // A wall along u at v = `at` (thickness t) or along v, over [lo, hi], with door gaps (floor
  // to ceiling); adds its segments, their faces and the doors' keep-out zones.
  int wall_index = 0;
  auto wall = [&](bool along_u, double at, double lo, double hi,
                  std::vector<std::pair<double, double>> doors) {
    std::sort(doors.begin(), doors.end());
    const int index = wall_index++;
    double from = lo;
    int segment = 0;
    auto rect = [&](double a, double b) {
      return along_u ? Rect{a, at - t / 2, b, at + t / 2} : Rect{at - t / 2, a, at + t / 2, b};
    };
    auto emit = [&](double a, double b) {
      if (b - a < 0.05) return;
      const Rect r = rect(a, b);
      object("wall_" + std::to_string(index) + "_" + std::to_string(segment++),
             "    " + w.box(r, 0.0, H) + "\n    texture: wall\n    texture_tile_m: [1.5, 1.5]\n");
      g.solid.push_back(r);
      faces.push_back({along_u, at - t / 2, a, b, -1, {}});
      faces.push_back({along_u, at + t / 2, a, b, +1, {}});
    };
    for (const auto& [d0, d1] : doors) {
      emit(from, d0);
      // Nothing stands in front of a door on either side.
      const double c = o.door_clearance_m;
      g.keep_out.push_back(along_u ? Rect{d0 - 0.3, at - c, d1 + 0.3, at + c}
                                   : Rect{at - c, d0 - 0.3, at + c, d1 + 0.3});
      from = d1;
    }
    emit(from, hi);
  };
  auto door_in = [&](double lo, double hi) {
    const double dw = rng.uniform(o.door_width_m[0], o.door_width_m[1]);
    const double c = rng.uniform(lo + 0.3 + dw / 2, hi - 0.3 - dw / 2);
    return std::pair{c - dw / 2, c + dw / 2};
  };

  // The corridor and the sides: rooms on both sides if there is room for two, else one.
  const double side_min = std::max(3.0, o.door_width_m[1] + 0.6 + 2 * t);
  const bool two_sides = Dv - wc >= 2 * side_min + 2 * t;
  const double vc0 = two_sides ? rng.uniform(side_min + t, Dv - wc - side_min - t) : 0.0;
  const double vc1 = vc0 + wc;
  g.keep_out.push_back({0.0, vc0, L, vc1});
  struct Side {
    double v0, v1, wall_v;
  };
  std::vector<Side> sides;
  if (two_sides) sides.push_back({0.0, vc0 - t, vc0 - t / 2});
  sides.push_back({vc1 + t, Dv, vc1 + t / 2});
  const bool open_hall = sides.size() == 2 && rng.uniform() < 0.25;
  for (std::size_t si = 0; si < sides.size(); ++si) {
    const Side& s = sides[si];
    const double room_min = side_min;
    const int max_rooms = std::clamp(static_cast<int>(L / room_min), 1, 3);
    const int n = uniform_int(rng, 1, max_rooms);
    // Partition positions: equal shares, each jittered within what keeps rooms >= room_min.
    std::vector<double> cuts{0.0};
    for (int k = 1; k < n; ++k) {
      const double nominal = L * k / n;
      const double slack = std::max(0.0, (L / n - room_min) / 2);
      cuts.push_back(nominal + rng.uniform(-slack, slack));
    }
    cuts.push_back(L);
    std::vector<std::pair<double, double>> corridor_doors;
    for (int k = 0; k < n; ++k) {
      const double a = cuts[static_cast<std::size_t>(k)] + (k > 0 ? t / 2 : 0.0);
      const double b = cuts[static_cast<std::size_t>(k) + 1] - (k + 1 < n ? t / 2 : 0.0);
      rooms.push_back({a, s.v0, b, s.v1});
      corridor_doors.push_back(door_in(a, b));
      if (k + 1 < n) {
        std::vector<std::pair<double, double>> doors;
        if (rng.uniform() < 0.5) doors.push_back(door_in(s.v0, s.v1));
        wall(false, cuts[static_cast<std::size_t>(k) + 1], s.v0, s.v1, doors);
      }
    }
    if (open_hall && si == 0) continue;  // this side opens onto the corridor
    wall(true, s.wall_v, 0.0, L, corridor_doors);
  }

  // Floor objects: rejection sampling in a room, away from keep-outs and other objects.
  // `against_wall`: pushed against one of the room's walls (cabinets, shelves).
  auto place = [&](double su, double sv, bool against_wall) -> std::optional<Rect> {
    for (int attempt = 0; attempt < 200; ++attempt) {
      const Rect& room = rooms[static_cast<std::size_t>(rng.next() % rooms.size())];
      double a = su, b = sv;
      if (rng.uniform() < 0.5) std::swap(a, b);
      if (a > room.u1 - room.u0 - 0.2 || b > room.v1 - room.v0 - 0.2) continue;
      double u = rng.uniform(room.u0 + 0.1 + a / 2, room.u1 - 0.1 - a / 2);
      double v = rng.uniform(room.v0 + 0.1 + b / 2, room.v1 - 0.1 - b / 2);
      if (against_wall) {
        switch (rng.next() % 4) {
          case 0:
            u = room.u0 + 0.02 + a / 2;
            break;
          case 1:
            u = room.u1 - 0.02 - a / 2;
            break;
          case 2:
            v = room.v0 + 0.02 + b / 2;
            break;
          default:
            v = room.v1 - 0.02 - b / 2;
            break;
        }
      }
      const Rect r{u - a / 2, v - b / 2, u + a / 2, v + b / 2};
      bool ok = true;
      for (const Rect& k : g.keep_out)
        ok = ok && !r.overlaps(k, 0.0);
      for (const Rect& f : g.floor_objects)
        ok = ok && !r.overlaps(f, o.clutter_gap_m);
      if (!ok) continue;
      g.floor_objects.push_back(r);
      g.solid.push_back(r);
      return r;
    }
    return std::nullopt;  // the rooms are full: fewer objects
  };

  // Clutter.
  const int rooms_n = static_cast<int>(rooms.size());
  const int clutter_n =
      uniform_int(rng, o.clutter_per_room[0] * rooms_n, o.clutter_per_room[1] * rooms_n);
  for (int k = 0; k < clutter_n; ++k) {
    const std::string name = "clutter_" + std::to_string(k);
    const std::string colour = dull_colour(rng, 0.35, 0.65);
    switch (rng.next() % 4) {
      case 0: {  // table: a top on four legs
        const double a = rng.uniform(0.8, 1.6), b = rng.uniform(0.6, 1.0), h = 0.75;
        if (const auto r = place(a, b, false)) {
          std::string parts =
              "    colour: " + colour + "\n    parts:\n      - " + w.box(*r, h - 0.04, h) + "\n";
          for (int leg = 0; leg < 4; ++leg) {
            const double lu = leg % 2 ? r->u1 - 0.05 : r->u0 + 0.05;
            const double lv = leg / 2 ? r->v1 - 0.05 : r->v0 + 0.05;
            parts += "      - " +
                     w.box({lu - 0.03, lv - 0.03, lu + 0.03, lv + 0.03}, 0.0, h - 0.04) + "\n";
          }
          object(name, parts);
        }
        break;
      }
      case 1: {  // cabinet or shelf against a wall
        const double a = rng.uniform(0.8, 1.6), b = rng.uniform(0.4, 0.6);
        const double h = std::min(rng.uniform(1.2, 2.0), H - 0.3);
        if (const auto r = place(a, b, true))
          object(name, "    colour: " + colour + "\n    " + w.box(*r, 0.0, h) + "\n");
        break;
      }
      case 2: {  // crate
        const double a = rng.uniform(0.5, 1.0), h = rng.uniform(0.4, 1.0);
        if (const auto r = place(a, a, false))
          object(name, "    colour: " + colour + "\n    " + w.box(*r, 0.0, h) + "\n");
        break;
      }
      default: {  // pillar, floor to ceiling
        const double radius = rng.uniform(0.15, 0.3);
        if (const auto r = place(2 * radius, 2 * radius, false))
          object(name, "    colour: " + colour + "\n    cylinder: {center: [" +
                           w.xy(0.5 * (r->u0 + r->u1), 0.5 * (r->v0 + r->v1)) + ", " +
                           Writer::num(H / 2) + "], radius: " + Writer::num(radius) +
                           ", height: " + Writer::num(H) + "}\n");
        break;
      }
    }
  }

  // Salient objects.
  const int salient_n = uniform_int(rng, o.salient_objects[0], o.salient_objects[1]);
  static const char* kPosterPatterns[] = {"painting", "landscape",   "portrait",
                                          "warning",  "prohibition", "fire"};
  for (int k = 0; k < salient_n; ++k) {
    const std::string name = "salient_" + std::to_string(k);
    const double kind = rng.uniform();
    if (kind < 0.5) {  // a poster on a wall face
      const char* pattern = kPosterPatterns[rng.next() % 6];
      const std::string p = pattern;
      const bool sign = p == "warning" || p == "prohibition" || p == "fire";
      const double pw = sign ? rng.uniform(0.4, 0.7) : rng.uniform(0.6, 1.4);
      const double ph = sign ? pw : rng.uniform(0.5, 1.0);
      const double zc = std::min(rng.uniform(1.0, 1.7), H - 0.1 - ph / 2);
      for (int attempt = 0; attempt < 100; ++attempt) {
        Face& f = faces[static_cast<std::size_t>(rng.next() % faces.size())];
        if (f.hi - f.lo < pw + 0.2) continue;
        const double c = rng.uniform(f.lo + 0.1 + pw / 2, f.hi - 0.1 - pw / 2);
        bool free = true;
        for (const auto& [a, b] : f.taken)
          free = free && (c + pw / 2 + 0.2 < a || c - pw / 2 - 0.2 > b);
        // Not across a wall that meets this face, nor behind something standing against it.
        const double n0 = f.at + 0.005 * f.normal_sign, n1 = f.at + 0.05 * f.normal_sign;
        const Rect footprint =
            f.along_u ? Rect{c - pw / 2, std::min(n0, n1), c + pw / 2, std::max(n0, n1)}
                      : Rect{std::min(n0, n1), c - pw / 2, std::max(n0, n1), c + pw / 2};
        for (const Rect& s : g.solid)
          free = free && !footprint.overlaps(s, 0.0);
        if (!free) continue;
        f.taken.emplace_back(c - pw / 2, c + pw / 2);
        const double off = f.at + 0.01 * f.normal_sign;
        const std::string centre = f.along_u ? w.xy(c, off) : w.xy(off, c);
        const std::string normal = f.along_u ? w.dir(0, f.normal_sign) : w.dir(f.normal_sign, 0);
        const int px = sign ? 192 : 256;
        std::ostringstream body;  // a stream: GCC 12 misreports "literal" + string as -Wrestrict
        body.imbue(std::locale::classic());
        body << "    salient: true\n    quad: {center: [" << centre << ", " << Writer::num(zc)
             << "], size: [" << Writer::num(pw) << ", " << Writer::num(ph)
             << "], normal: " << normal << "}\n    texture: {pattern: " << pattern << ", size_px: ["
             << px << ", " << (sign ? px : static_cast<int>(px * ph / pw))
             << "], seed: " << rng.next() % 100000 << "}\n";
        object(name, body.str());
        break;
      }
    } else if (kind < 0.7) {  // coloured furniture: a sofa-like block or a box
      const double a = rng.uniform(0.6, 1.8), b = rng.uniform(0.5, 0.9);
      const double h = rng.uniform(0.4, 1.0);
      if (const auto r = place(a, b, rng.uniform() < 0.5))
        object(name, "    salient: true\n    colour: " + vivid_colour(rng) + "\n    " +
                         w.box(*r, 0.0, h) + "\n");
    } else if (kind < 0.85) {  // a person: legs, torso, head
      if (const auto r = place(0.5, 0.5, false)) {
        const double cu = 0.5 * (r->u0 + r->u1), cv = 0.5 * (r->v0 + r->v1);
        const double tall = rng.uniform(1.6, 1.85);
        const std::string clothes = vivid_colour(rng);
        object(name,
               "    salient: true\n    colour: " + clothes + "\n    parts:\n      - " +
                   w.box({cu - 0.15, cv - 0.12, cu + 0.15, cv + 0.12}, 0.0, 0.5 * tall) +
                   "\n      - " +
                   w.box({cu - 0.22, cv - 0.13, cu + 0.22, cv + 0.13}, 0.5 * tall, 0.86 * tall) +
                   "\n      - {sphere: {center: [" + w.xy(cu, cv) + ", " +
                   Writer::num(0.93 * tall) +
                   "], radius: 0.11}, colour: " + colour_hex(0.91, 0.77, 0.63) + "}\n");
      }
    } else {  // a fire extinguisher against a wall
      if (const auto r = place(0.3, 0.3, true)) {
        const double cu = 0.5 * (r->u0 + r->u1), cv = 0.5 * (r->v0 + r->v1);
        object(name, extinguisher(w, cu, cv));
      }
    }
  }

  // The start: anywhere in the rooms or the corridor, its collision box (grown) clear of every
  // wall and floor object, at 0.8-1.4 m.
  const Vec3d box = sim::kCollisionBoxSize_m;
  std::optional<std::array<double, 3>> start;
  for (int attempt = 0; attempt < 2000 && !start; ++attempt) {
    const double m = o.start_margin_m;
    const double hu = (swap ? box.y() : box.x()) / 2 + m, hv = (swap ? box.x() : box.y()) / 2 + m;
    const double u = rng.uniform(hu, L - hu), v = rng.uniform(hv, Dv - hv);
    const Rect r{u - hu, v - hv, u + hu, v + hv};
    bool ok = true;
    for (const Rect& s : g.solid)
      ok = ok && !r.overlaps(s, 0.0);
    const double z_max = std::min(1.4, H - box.z() / 2 - m);
    if (ok) start = std::array<double, 3>{u, v, rng.uniform(0.8, z_max)};
  }
  if (!start) throw std::logic_error("generate_scene_yaml: no free start position");
  const double yaw = rng.uniform(-180.0, 180.0);

  // What was placed (a draw that found no free place is left out).
  const std::string body = g.objects.str();
  std::size_t salient_placed = 0;
  for (std::size_t at = body.find("salient: true"); at != std::string::npos;
       at = body.find("salient: true", at + 1))
    ++salient_placed;
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << "# Generated by vsep::io::generate_scene_yaml (vsep generate-scene --seed " << o.seed
      << "): " << rooms.size() << " rooms" << (open_hall ? " (one side an open hall)" : "")
      << " along a " << Writer::num(wc) << " m corridor, " << salient_placed << " of " << salient_n
      << " salient objects placed.\n"
      << "# Options: " << options_line(o) << "\n"
      << "# Format: data/scenes/README.md. Regenerate rather than edit.\n"
      << "vsep_scene: 1\nname: gen_" << o.seed << "\n"
      << "bounds: {min: [0, 0, 0], max: [" << Writer::num(W) << ", " << Writer::num(D) << ", "
      << Writer::num(H) << "]}\n"
      << "start: {position: [" << w.xy((*start)[0], (*start)[1]) << ", " << Writer::num((*start)[2])
      << "], yaw_deg: " << Writer::num(yaw) << "}\n\n"
      << shell_textures(rng) << "\nobjects:\n"
      << body;
  std::string text = out.str();
  try {
    (void)parse_scene(text, "gen_" + std::to_string(o.seed) + ".yaml");
  } catch (const std::exception& e) {
    throw std::logic_error(std::string("generate_scene_yaml: the generated scene does not load: ") +
                           e.what());
  }
  return text;
}

}  // namespace vsep::io

namespace vsep::io {

void WarehouseOptions::validate() const {
  auto check = [](const char* name, double x, double lo, double hi) {
    if (!(std::isfinite(x) && x >= lo && x <= hi)) {
      std::ostringstream m;
      m.imbue(std::locale::classic());
      m << name << ": need " << lo << " <= " << name << " <= " << hi;
      throw std::invalid_argument(m.str());
    }
  };
  check("aisle_min_m", aisle_min_m, 1.7, 6.0);  // the collision box and two 0.4 m voxels
  check("perimeter_m", perimeter_m, aisle_min_m, 10.0);
  check("height_m", height_m, 3.0, 20.0);
  check("rack_headroom_m", rack_headroom_m, 0.5, height_m - 2.0);  // racks >= 2 m tall
  // One rack row (up to 2.4 m deep) and one bay (>= 3 m) between the perimeter aisles.
  check("length_m", length_m, 2 * perimeter_m + 4.0, 1000.0);
  check("width_m", width_m, 2 * perimeter_m + 3.0, 1000.0);
  check("hall_length_m", hall_length_m, 2 * perimeter_m + 4.0, 1000.0);
  check("salient_per_100m2", salient_per_100m2, 0.0, 10.0);
}

std::string generate_warehouse_yaml(const WarehouseOptions& o) {
  o.validate();
  Rng rng(o.seed * 0xD1B54A32D192ED03ull + 0x3A2E40ull);
  const double L = o.length_m, D = o.width_m, H = o.height_m, P = o.perimeter_m;
  const Writer w(false, H);
  constexpr double kFireWall = 0.2;
  auto name_of = [&] {
    std::ostringstream n;
    n.imbue(std::locale::classic());
    auto shortest = [](double x) {  // "30", "22.5"
      char buf[32];
      return std::string(buf, std::to_chars(buf, buf + sizeof buf, x).ptr);
    };
    n << "warehouse_" << shortest(L) << "x" << shortest(D) << "x" << shortest(H) << "_" << o.seed;
    std::string s = n.str();
    std::replace(s.begin(), s.end(), '.', 'p');  // "22.5x..." would read as a file suffix
    return s;
  };
  std::ostringstream objects;
  objects.imbue(std::locale::classic());
  auto object = [&](const std::string& name, const std::string& body) {
    objects << "  - name: " << name << "\n" << body;
  };
  objects << shell_objects(L, D, H);

  // Faces that can carry signs: rack ends and walls, up to z_max.
  struct SignFace {
    bool along_x;  // the face runs along x (a face of constant y)
    double at, lo, hi, z_max;
    int normal_sign;
    std::vector<std::pair<double, double>> taken;
  };
  std::vector<SignFace> rack_ends, walls;
  walls.push_back({true, 0.0, 0.0, L, H - 0.3, +1, {}});
  walls.push_back({true, D, 0.0, L, H - 0.3, -1, {}});
  walls.push_back({false, 0.0, 0.0, D, H - 0.3, +1, {}});
  walls.push_back({false, L, 0.0, D, H - 0.3, -1, {}});
  std::vector<Rect> solid, keep_out;  // (u, v) = (x, y)

  // Halls: fire walls across x with two doors (one if the building is narrow), 4 m high or to
  // the ceiling, a lintel above.
  const int halls = std::max(1, static_cast<int>(std::lround(L / o.hall_length_m)));
  std::vector<double> hall_edges{0.0};
  for (int k = 1; k < halls; ++k)
    hall_edges.push_back(L * k / halls + rng.uniform(-1.0, 1.0));
  hall_edges.push_back(L);
  const double door_h = std::min(H, 4.0);
  for (int k = 1; k < halls; ++k) {
    const double x = hall_edges[static_cast<std::size_t>(k)];
    const int doors = D >= 25.0 ? 2 : 1;
    std::vector<std::pair<double, double>> gaps;
    for (int d = 0; d < doors; ++d) {
      const double dw = rng.uniform(o.aisle_min_m + 0.6, o.aisle_min_m + 1.2);
      const double lo = D * d / doors + 0.5 + dw / 2, hi = D * (d + 1) / doors - 0.5 - dw / 2;
      const double c = rng.uniform(lo, hi);
      gaps.emplace_back(c - dw / 2, c + dw / 2);
      keep_out.push_back({x - 1.5, c - dw / 2 - 0.3, x + 1.5, c + dw / 2 + 0.3});
    }
    double from = 0.0;
    int seg = 0;
    auto emit = [&](double a, double b, double z0, double z1) {
      if (b - a < 0.05 || z1 - z0 < 0.05) return;
      const Rect r{x - kFireWall / 2, a, x + kFireWall / 2, b};
      object("firewall_" + std::to_string(k) + "_" + std::to_string(seg++),
             "    " + w.box(r, z0, z1) + "\n    texture: wall\n    texture_tile_m: [1.5, 1.5]\n");
      if (z0 == 0.0) {
        solid.push_back(r);
        walls.push_back({false, x - kFireWall / 2, a, b, H - 0.3, -1, {}});
        walls.push_back({false, x + kFireWall / 2, a, b, H - 0.3, +1, {}});
      }
    };
    for (const auto& [g0, g1] : gaps) {
      emit(from, g0, 0.0, H);
      emit(g0, g1, door_h, H);  // lintel
      from = g1;
    }
    emit(from, D, 0.0, H);
  }

  // Racks: rows along x, single or back to back, aisles between rows, bays cut by cross
  // aisles; the perimeter strip stays free along the walls and the fire walls.
  int racks = 0;
  const double cross_min = std::max(3.0, o.aisle_min_m);  // cross aisles, m
  for (int k = 0; k < halls; ++k) {
    const double xa = hall_edges[static_cast<std::size_t>(k)] + (k > 0 ? kFireWall / 2 : 0.0) + P;
    const double xb =
        hall_edges[static_cast<std::size_t>(k) + 1] - (k + 1 < halls ? kFireWall / 2 : 0.0) - P;
    double y = P;
    for (;;) {
      const double depth = rng.uniform() < 0.3 ? rng.uniform(0.9, 1.2) : rng.uniform(2.0, 2.4);
      if (y + depth > D - P) break;
      const double h = std::min(H - o.rack_headroom_m, rng.uniform(2.6, 4.5));
      double x = xa;
      while (xb - x >= 3.0) {
        double len = rng.uniform(8.0, 16.0);
        if (x + len > xb || xb - (x + len) < 3.0 + cross_min + 0.6) len = xb - x;  // no stub bay
        const Rect r{x, y, x + len, y + depth};
        object("rack_" + std::to_string(racks++),
               "    " + w.box(r, 0.0, h) + "\n    texture: rack\n    texture_tile_m: [2.0, 2.0]\n");
        solid.push_back(r);
        rack_ends.push_back({false, x, y, y + depth, h - 0.2, -1, {}});
        rack_ends.push_back({false, x + len, y, y + depth, h - 0.2, +1, {}});
        x += len + rng.uniform(cross_min, cross_min + 0.6);
      }
      y += depth + rng.uniform(o.aisle_min_m, o.aisle_min_m + 0.8);
    }
  }

  // Floor objects against the walls (pallets, extinguishers), in the perimeter strip, away
  // from doors and from each other; they leave at least aisle_min_m of the strip free.
  auto place_by_wall = [&](double along, double out) -> std::optional<Rect> {
    for (int attempt = 0; attempt < 200; ++attempt) {
      const int side = static_cast<int>(rng.next() % 4);
      const bool along_x = side < 2;
      const double len = along_x ? L : D;
      if (len < along + 0.4) continue;
      const double c = rng.uniform(0.2 + along / 2, len - 0.2 - along / 2);
      Rect r{};
      switch (side) {
        case 0:
          r = {c - along / 2, 0.02, c + along / 2, 0.02 + out};
          break;
        case 1:
          r = {c - along / 2, D - 0.02 - out, c + along / 2, D - 0.02};
          break;
        case 2:
          r = {0.02, c - along / 2, 0.02 + out, c + along / 2};
          break;
        default:
          r = {L - 0.02 - out, c - along / 2, L - 0.02, c + along / 2};
          break;
      }
      bool ok = true;
      for (const Rect& s : solid)
        ok = ok && !r.overlaps(s, 0.5);
      for (const Rect& s : keep_out)
        ok = ok && !r.overlaps(s, 0.0);
      if (!ok) continue;
      solid.push_back(r);
      return r;
    }
    return std::nullopt;
  };
  const double floor_m2 = L * D;
  // The deepest a wall object may be: it stands 0.02 m off the wall and leaves aisle_min_m.
  const double pallet_out = std::min(1.2, P - o.aisle_min_m - 0.02);
  const int pallets = pallet_out >= 0.6 ? static_cast<int>(floor_m2 / 150.0) : 0;
  for (int k = 0; k < pallets; ++k) {
    const double h = rng.uniform(0.15, 1.2);
    if (const auto r = place_by_wall(rng.uniform(1.0, 1.3), rng.uniform(0.6, pallet_out)))
      object("pallet_" + std::to_string(k),
             "    colour: " + dull_colour(rng, 0.4, 0.6) + "\n    " + w.box(*r, 0.0, h) + "\n");
  }

  // Salient objects: signs on rack ends (most) and walls, extinguishers and coloured pallets
  // by the walls. Floor objects first, so that no sign is placed behind one.
  const int salient_n = static_cast<int>(std::lround(o.salient_per_100m2 * floor_m2 / 100.0));
  std::vector<double> kinds(static_cast<std::size_t>(salient_n));
  for (double& k : kinds)
    k = rng.uniform();
  static const char* kSigns[] = {"warning", "prohibition", "fire"};
  int placed = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (int k = 0; k < salient_n; ++k) {
      const std::string name = "salient_" + std::to_string(k);
      const double kind = kinds[static_cast<std::size_t>(k)];
      if ((kind < 0.75) != (pass == 1)) continue;
      if (kind < 0.75) {
        std::vector<SignFace>& faces = kind < 0.55 && !rack_ends.empty() ? rack_ends : walls;
        const double s = rng.uniform(0.4, 0.7);
        for (int attempt = 0; attempt < 100; ++attempt) {
          SignFace& f = faces[static_cast<std::size_t>(rng.next() % faces.size())];
          if (f.hi - f.lo < s + 0.2 || f.z_max < 1.2 + s) continue;
          const double c = rng.uniform(f.lo + 0.1 + s / 2, f.hi - 0.1 - s / 2);
          bool free = true;
          for (const auto& [a, b] : f.taken)
            free = free && (c + s / 2 + 0.2 < a || c - s / 2 - 0.2 > b);
          const double n0 = f.at + 0.005 * f.normal_sign, n1 = f.at + 0.05 * f.normal_sign;
          const Rect footprint =
              f.along_x ? Rect{c - s / 2, std::min(n0, n1), c + s / 2, std::max(n0, n1)}
                        : Rect{std::min(n0, n1), c - s / 2, std::max(n0, n1), c + s / 2};
          for (const Rect& r : solid)
            free = free && !footprint.overlaps(r, 0.0);
          if (!free) continue;
          f.taken.emplace_back(c - s / 2, c + s / 2);
          const double off = f.at + 0.01 * f.normal_sign;
          const double zc = rng.uniform(1.2 + s / 2, std::min(f.z_max, 2.6) - s / 2 + 1e-9);
          std::ostringstream body;
          body.imbue(std::locale::classic());
          body << "    salient: true\n    quad: {center: ["
               << (f.along_x ? w.xy(c, off) : w.xy(off, c)) << ", " << Writer::num(zc)
               << "], size: [" << Writer::num(s) << ", " << Writer::num(s)
               << "], normal: " << (f.along_x ? w.dir(0, f.normal_sign) : w.dir(f.normal_sign, 0))
               << "}\n    texture: {pattern: " << kSigns[rng.next() % 3]
               << ", size_px: [192, 192], seed: " << rng.next() % 100000 << "}\n";
          object(name, body.str());
          ++placed;
          break;
        }
      } else if (kind < 0.9) {
        if (pallet_out < 0.3) continue;  // no room by the walls
        if (const auto r = place_by_wall(0.3, 0.3)) {
          const double cu = 0.5 * (r->u0 + r->u1), cv = 0.5 * (r->v0 + r->v1);
          object(name, extinguisher(w, cu, cv));
          ++placed;
        }
      } else if (pallet_out >= 0.6) {
        const double h = rng.uniform(0.3, 1.0);
        if (const auto r = place_by_wall(rng.uniform(1.0, 1.3), rng.uniform(0.6, pallet_out))) {
          object(name, "    salient: true\n    colour: " + vivid_colour(rng) + "\n    " +
                           w.box(*r, 0.0, h) + "\n");
          ++placed;
        }
      }
    }

  // The start: in the perimeter strip, its collision box (grown by 0.3 m) clear of everything.
  const Vec3d box = sim::kCollisionBoxSize_m;
  std::optional<std::array<double, 3>> start;
  for (int attempt = 0; attempt < 2000 && !start; ++attempt) {
    const double hu = box.x() / 2 + 0.3, hv = box.y() / 2 + 0.3;
    const double u = rng.uniform(hu, L - hu), v = rng.uniform(hv, P - hv);
    const Rect r{u - hu, v - hv, u + hu, v + hv};
    bool ok = true;
    for (const Rect& s : solid)
      ok = ok && !r.overlaps(s, 0.0);
    if (ok) start = std::array<double, 3>{u, v, rng.uniform(0.8, 1.4)};
  }
  if (!start) throw std::logic_error("generate_warehouse_yaml: no free start position");
  const double yaw = rng.uniform(-180.0, 180.0);

  const std::string name = name_of();
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << "# Generated by vsep::io::generate_warehouse_yaml: a " << Writer::num(L) << " x "
      << Writer::num(D) << " x " << Writer::num(H) << " m warehouse, " << halls << " hall"
      << (halls > 1 ? "s" : "") << ", " << racks << " racks, " << placed << " of " << salient_n
      << " salient objects placed.\n"
      << "# Options: --warehouse " << Writer::num(L) << "x" << Writer::num(D) << "x"
      << Writer::num(H) << " --seed " << o.seed << " (hall " << Writer::num(o.hall_length_m)
      << ", aisle " << Writer::num(o.aisle_min_m) << ", perimeter " << Writer::num(P)
      << ", rack headroom " << Writer::num(o.rack_headroom_m) << " m) --salient-per-100m2 "
      << Writer::num(o.salient_per_100m2) << "\n"
      << "# Format: data/scenes/README.md. Regenerate rather than edit.\n"
      << "vsep_scene: 1\nname: " << name << "\n"
      << "bounds: {min: [0, 0, 0], max: [" << Writer::num(L) << ", " << Writer::num(D) << ", "
      << Writer::num(H) << "]}\n"
      << "start: {position: [" << w.xy((*start)[0], (*start)[1]) << ", " << Writer::num((*start)[2])
      << "], yaw_deg: " << Writer::num(yaw) << "}\n\n"
      << shell_textures(rng) << "  rack: {pattern: noise, colour: " << dull_colour(rng, 0.45, 0.6)
      << ", amplitude: 0.08, feature_px: 16, size_px: [128, 128], seed: " << rng.next() % 1000
      << "}\n\nobjects:\n"
      << objects.str();
  std::string text = out.str();
  try {
    (void)parse_scene(text, name + ".yaml");
  } catch (const std::exception& e) {
    throw std::logic_error(
        std::string("generate_warehouse_yaml: the generated scene does not load: ") + e.what());
  }
  return text;
}

}  // namespace vsep::io
