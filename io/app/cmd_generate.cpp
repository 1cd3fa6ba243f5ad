// vsep generate-scene --seed N [-o FILE.yaml] [--length A,B] [--width A,B] [--height A,B]
//                     [--salient A,B] [--clutter A,B]
//
// Writes a generated indoor scene (io/scene_generator.hpp: rooms along a corridor, doors,
// clutter, salient objects, a free start) as a scene file, and says how to look at it.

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
  std::string output;  // default gen_<seed>.yaml
};

int run_generate(const GenerateOptions& o) {
  const std::string text = io::generate_scene_yaml(o.gen);
  const std::string out =
      o.output.empty() ? "gen_" + std::to_string(o.gen.seed) + ".yaml" : o.output;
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
  cmd->callback([o, &run] { run = [o] { return run_generate(*o); }; });
}

}  // namespace vsep::cli
