// vsep generate-scene --seed N [-o FILE.yaml] [--length A,B] [--width A,B] [--height A,B]
//                     [--salient A,B] [--clutter A,B]
// vsep generate-scene --seed N --warehouse LxDxH [--salient-per-100m2 X] [-o FILE.yaml]
//
// Writes a generated indoor scene (io/scene_generator.hpp: rooms along a corridor, doors,
// clutter, salient objects, a free start; or a warehouse of racks, aisles and signs) as a scene
// file, and says how to look at it.

#include <charconv>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "vsep/io/atomic_file.hpp"
#include "vsep/io/scene_file.hpp"
#include "vsep/io/scene_generator.hpp"
#include "vsep/sim/world.hpp"

namespace vsep::cli {
namespace {

struct GenerateOptions {
  io::SceneGeneratorOptions gen;
  std::string warehouse;  // "LxDxH" in metres: a warehouse instead of rooms
  bool warehouse_given = false;
  double salient_per_100m2 = io::WarehouseOptions{}.salient_per_100m2;
  std::string output;  // default gen_<seed>.yaml or warehouse_<L>x<D>x<H>_<seed>.yaml
};

/// "120x80x5" -> {120, 80, 5}; throws CLI::ValidationError otherwise.
io::WarehouseOptions parse_warehouse(const std::string& text) {
  io::WarehouseOptions w;
  double* dims[3] = {&w.length_m, &w.width_m, &w.height_m};
  std::size_t from = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t to = i < 2 ? text.find('x', from) : text.size();
    const std::string part = to == std::string::npos ? "" : text.substr(from, to - from);
    const char* end = part.data() + part.size();
    const auto r = std::from_chars(part.data(), end, *dims[i]);
    if (part.empty() || r.ec != std::errc() || r.ptr != end)
      throw CLI::ValidationError(
          "--warehouse",
          "expected LENGTHxWIDTHxHEIGHT in metres, e.g. 60x40x5, not '" + text + "'");
    from = to + 1;
  }
  return w;
}

int run_generate(const GenerateOptions& o) {
  std::string text, stem;
  if (o.warehouse_given) {
    io::WarehouseOptions w = parse_warehouse(o.warehouse);
    w.seed = o.gen.seed;
    w.salient_per_100m2 = o.salient_per_100m2;
    text = io::generate_warehouse_yaml(w);
    const std::size_t at = text.find("\nname: ") + 7;
    stem = text.substr(at, text.find('\n', at) - at);
  } else {
    text = io::generate_scene_yaml(o.gen);
    stem = "gen_" + std::to_string(o.gen.seed);
  }
  const std::string out = o.output.empty() ? stem + ".yaml" : o.output;
  io::write_file_atomic(out, std::string_view(text));
  const sim::SceneSpec spec = io::load_scene(out);
  std::size_t salient = 0;
  for (const sim::ObjectSpec& obj : spec.objects)
    salient += obj.salient ? 1 : 0;
  const Vec3d size = spec.bounds.size();
  std::printf("wrote %s: scene %s, %.1f x %.1f x %.1f m, %zu objects (%zu salient)\n", out.c_str(),
              spec.name.c_str(), size.x(), size.y(), size.z(), spec.objects.size(), salient);
  std::printf("look at it: vsep scene %s -o %s_top.png; fly it: vsep run --scene %s\n", out.c_str(),
              spec.name.c_str(), out.c_str());
  return 0;
}

}  // namespace

void add_generate(CLI::App& app, Runner& run) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "generate-scene",
      "Write a generated indoor scene (rooms, corridor, doors, clutter, salient objects)");
  io::SceneGeneratorOptions& g = o->gen;
  cmd->add_option("--seed", g.seed, "the scene's seed (the same seed gives the same file)")
      ->capture_default_str();
  cmd->add_option("-o,--output", o->output, "scene file to write (default: gen_<seed>.yaml)");
  cmd->add_option("--length", g.length_m, "range of the length along the corridor, m")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--width", g.width_m, "range of the width across the corridor, m")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--height", g.height_m, "range of the height, m")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--salient", g.salient_objects, "range of the number of salient objects")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--clutter", g.clutter_per_room, "range of the clutter per room")
      ->delimiter(',')
      ->capture_default_str();
  CLI::Option* wh =
      cmd->add_option("--warehouse", o->warehouse,
                      "a warehouse of LENGTHxWIDTHxHEIGHT m instead of rooms, e.g. 120x80x5 "
                      "(rows of racks, fire walls with doors every ~40 m, signs)");
  cmd->add_option("--salient-per-100m2", o->salient_per_100m2,
                  "with --warehouse: salient objects per 100 m^2 of floor")
      ->capture_default_str()
      ->needs(wh);
  for (const char* name : {"--length", "--width", "--height", "--salient", "--clutter"})
    wh->excludes(cmd->get_option(name));
  cmd->callback([o, wh, &run] {
    o->warehouse_given = wh->count() > 0;
    if (o->warehouse_given) (void)parse_warehouse(o->warehouse);  // refused before any work
    run = [o] { return run_generate(*o); };
  });
}

}  // namespace vsep::cli
