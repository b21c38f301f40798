#include "app/program_options.hpp"

#include "core/logging.hpp"

namespace livgo::cli {

ProgramOptions load_program_options(const std::string& config_file,
                                    const std::vector<std::string>& overrides) {
  Config config = config_file.empty() ? Config() : Config::load_file(config_file);
  for (const auto& assignment : overrides) config.apply_override(assignment);
  ProgramOptions options;
  options.for_each_section([&](const char* name, auto& section) { config.read(name, section); });
  config.check_all_sections_read();
  parse_log_level(options.log.level);  // validate early, with the key's name in the message
  return options;
}

std::string to_yaml(ProgramOptions& options) {
  ConfigWriter writer;
  options.for_each_section([&](const char* name, auto& section) { writer.add(name, section); });
  return writer.yaml();
}

}  // namespace livgo::cli
