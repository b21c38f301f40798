#include "app/cli.hpp"

namespace livgo::cli {

void ConfigArgs::add_to(CLI::App& command) {
  command.add_option("-c,--config", config_file, "YAML configuration file (see config/)");
  command.add_option("--set", overrides, "Override a config value: section.key=value (repeatable)")
      ->type_name("KEY=VALUE");
}

}  // namespace livgo::cli
