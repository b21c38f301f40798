#include <iostream>
#include <memory>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/program_options.hpp"

namespace livgo::cli {

void register_config_command(CLI::App& app) {
  auto* config = app.add_subcommand("config", "Check a configuration file or show the effective one");
  config->require_subcommand(1);

  auto show_args = std::make_shared<ConfigArgs>();
  auto* show = config->add_subcommand(
      "show", "Print the effective configuration (defaults + file + --set) as YAML");
  show_args->add_to(*show);
  show->callback([show_args] {
    ProgramOptions options = load_program_options(show_args->config_file, show_args->overrides);
    std::cout << to_yaml(options);
  });

  auto check_args = std::make_shared<ConfigArgs>();
  auto* check = config->add_subcommand("check", "Validate a configuration file; exit 1 if invalid");
  check_args->add_to(*check);
  check->get_option("--config")->required();
  check->callback([check_args] {
    load_program_options(check_args->config_file, check_args->overrides);
    std::cout << check_args->config_file << ": ok\n";
  });
}

}  // namespace livgo::cli
