// The warehouse generator (io/scene_generator.hpp, generate_warehouse_yaml): halls, racks,
// aisles, signs. Shares its parts with the room generator (scene_generator_parts.hpp).

#include <algorithm>
#include <cmath>
#include <locale>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "scene_generator_parts.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/io/scene_generator.hpp"
#include "vsep/sim/world.hpp"

namespace vsep::io {
using namespace gen;  // NOLINT: the generators' shared parts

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
  std::vector<Face> rack_ends, walls;  // (u, v) = (x, y)
  walls.push_back({true, 0.0, 0.0, L, +1, {}, H - 0.3});
  walls.push_back({true, D, 0.0, L, -1, {}, H - 0.3});
  walls.push_back({false, 0.0, 0.0, D, +1, {}, H - 0.3});
  walls.push_back({false, L, 0.0, D, -1, {}, H - 0.3});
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
        walls.push_back({false, x - kFireWall / 2, a, b, -1, {}, H - 0.3});
        walls.push_back({false, x + kFireWall / 2, a, b, +1, {}, H - 0.3});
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
        rack_ends.push_back({false, x, y, y + depth, -1, {}, h - 0.2});
        rack_ends.push_back({false, x + len, y, y + depth, +1, {}, h - 0.2});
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
        std::vector<Face>& faces = kind < 0.55 && !rack_ends.empty() ? rack_ends : walls;
        const double s = rng.uniform(0.4, 0.7);
        for (int attempt = 0; attempt < 100; ++attempt) {
          Face& f = faces[static_cast<std::size_t>(rng.next() % faces.size())];
          if (f.hi - f.lo < s + 0.2 || f.z_max < 1.2 + s) continue;
          const double c = rng.uniform(f.lo + 0.1 + s / 2, f.hi - 0.1 - s / 2);
          if (!f.free_for(c, s, solid)) continue;
          f.taken.emplace_back(c - s / 2, c + s / 2);
          const double off = f.at + 0.01 * f.normal_sign;
          const double zc = rng.uniform(1.2 + s / 2, std::min(f.z_max, 2.6) - s / 2 + 1e-9);
          std::ostringstream body;
          body.imbue(std::locale::classic());
          body << "    salient: true\n    quad: {center: ["
               << (f.along_u ? w.xy(c, off) : w.xy(off, c)) << ", " << Writer::num(zc)
               << "], size: [" << Writer::num(s) << ", " << Writer::num(s)
               << "], normal: " << (f.along_u ? w.dir(0, f.normal_sign) : w.dir(f.normal_sign, 0))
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
