#pragma once
// Conventions for subcommands. Each module that owns commands provides register functions in
// its folder's cli/ subfolder (e.g. core/cli/config_command.cpp); app/main.cpp calls them.
// A command's callback throws livgo::Error for runtime failures (exit 1, one line) and
// CLI::ValidationError for usage errors (exit 2 with the usage line).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace livgo::cli {

// Options every command shares; filled before any callback runs.
struct GlobalOptions {
  std::string log_level = "info";
};

// The `--config FILE` + repeated `--set key=value` pair that every config-driven command uses.
struct ConfigArgs {
  std::string config_file;
  std::vector<std::string> overrides;
  void add_to(CLI::App& command);
};

}  // namespace livgo::cli
