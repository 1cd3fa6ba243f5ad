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

#include "scene_generator_parts.hpp"
#include "vsep/engine/planner/sampling.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/sim/world.hpp"

namespace vsep::io {
using namespace gen;  // NOLINT: the generators' shared parts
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
        if (!f.free_for(c, pw, g.solid)) continue;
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
