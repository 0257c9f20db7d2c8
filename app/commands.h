// The spreadlab command line: one file per subcommand (app/cmd_<name>.cpp). Each file registers
// itself with one line at namespace scope:
//   static const spreadlab::app::CommandRegistrar reg("patches", &add_patches_command);
// where add_patches_command(CLI::App&) adds the subcommand, its options and its callback.
// A callback throws InputError for bad input (exit 2) and anything else for failures (exit 1).
#pragma once
#include <CLI/CLI.hpp>
#include <string>

namespace spreadlab::app {

using AddCommandFn = void (*)(CLI::App&);

struct CommandRegistrar {
  CommandRegistrar(const char* name, AddCommandFn add);
};

// All registered commands, sorted by name (stable --help output).
void add_all_commands(CLI::App& app);

}  // namespace spreadlab::app
