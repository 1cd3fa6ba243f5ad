#pragma once
// Subcommands of the `vsep` tool. Each lives in its own cmd_<name>.cpp and registers
// itself on the CLI11 app; the callback runs the command and returns the exit code.

#include <CLI/CLI.hpp>
#include <functional>

namespace vsep::cli {

/// Set by the chosen subcommand's callback; main() returns it.
using Runner = std::function<int()>;

// One line per subcommand.
void add_render(CLI::App& app, Runner& run);
void add_scene(CLI::App& app, Runner& run);
void add_saliency(CLI::App& app, Runner& run);
void add_run(CLI::App& app, Runner& run);
void add_compare(CLI::App& app, Runner& run);    // cmd_compare.cpp
void add_integrate(CLI::App& app, Runner& run);  // cmd_integrate.cpp
void add_map(CLI::App& app, Runner& run);        // cmd_map.cpp
void add_labels(CLI::App& app, Runner& run);     // cmd_labels.cpp
void add_generate(CLI::App& app, Runner& run);   // cmd_generate.cpp
void add_campaign(CLI::App& app, Runner& run);   // cmd_campaign.cpp
void add_replay(CLI::App& app, Runner& run);     // ros/app/cmd_replay.cpp (or _unavailable)

}  // namespace vsep::cli
