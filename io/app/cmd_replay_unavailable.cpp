// `vsep replay` in a build without the ROS 1 parts (VSEP_ROS off or the packages absent):
// the command exists so that its name is known, and says how to get it.

#include <cstdio>

#include "commands.hpp"

namespace vsep::cli {

void add_replay(CLI::App& app, Runner& run) {
  CLI::App* cmd = app.add_subcommand(
      "replay", "Integrate a recorded flight (ROS 1 bag); not in this build (no ROS 1)");
  cmd->allow_extras();
  cmd->callback([&run] {
    run = [] {
      std::fprintf(stderr,
                   "vsep replay: this vsep was built without the ROS 1 parts; install them with "
                   "scripts/install-deps.sh --ros and rebuild (cmake detects them)\n");
      return 2;
    };
  });
}

}  // namespace vsep::cli
