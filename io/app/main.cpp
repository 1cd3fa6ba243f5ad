// vsep: the command-line tool.

#include <CLI/CLI.hpp>
#include <exception>
#include <functional>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "vsep/engine/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"vsep: visual saliency-aware receding-horizon exploration"};
  app.require_subcommand(1);
  app.set_version_flag("--version",
                       std::string("vsep ") + vsep::version() + " (" + vsep::build_info() + ")");

  vsep::cli::Runner run;
  vsep::cli::add_render(app, run);
  vsep::cli::add_scene(app, run);
  vsep::cli::add_saliency(app, run);
  vsep::cli::add_run(app, run);
  vsep::cli::add_compare(app, run);
  vsep::cli::add_integrate(app, run);
  vsep::cli::add_map(app, run);
  vsep::cli::add_labels(app, run);
  vsep::cli::add_generate(app, run);
  vsep::cli::add_campaign(app, run);
  vsep::cli::add_replay(app, run);

  // CLI11 would say only "A subcommand is required" for a misspelt one.
  if (argc > 1 && argv[1][0] != '-') {
    const CLI::App& all = app;
    bool known = false;
    std::string names;
    for (const CLI::App* sub : all.get_subcommands(std::function<bool(const CLI::App*)>{})) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "vsep: unknown command '" << argv[1] << "' (the commands: " << names
                << "; vsep --help)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return run ? run() : 0;
  } catch (const std::exception& e) {
    std::cerr << "vsep: error: " << e.what() << "\n";
    return 1;
  }
}
