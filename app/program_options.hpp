#pragma once
// The whole program's configuration: every section any module reads. The app is the one place
// that knows all of them, so `livgo config show|check` and the pipeline agree on what a valid
// file is. Modules add their options struct here as they grow.
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/rig.hpp"
#include "pipeline/map_pipeline.hpp"

namespace livgo::cli {

struct LogOptions {
  std::string level = "info";  // trace, debug, info, warn, error, off
  void bind(ConfigSection& s) { s.field("level", level, "log level"); }
};

struct ProgramOptions {
  LogOptions log;
  pipeline::MapOptions map;  // rig, estimator stages, stream, outputs

  const RigOptions& rig() const { return map.estimator.rig; }

  // Visits (section name, options) for every section.
  template <class Visitor>
  void for_each_section(Visitor&& visit) {
    visit("log", log);
    map.for_each_section(visit);
  }
};

// Loads FILE (empty: defaults only), applies the --set overrides in order, reads every section
// and rejects unknown sections and keys. Throws livgo::Error naming file, line and key.
ProgramOptions load_program_options(const std::string& config_file,
                                    const std::vector<std::string>& overrides);

// The effective values as YAML, a valid config file itself.
std::string to_yaml(ProgramOptions& options);

}  // namespace livgo::cli
