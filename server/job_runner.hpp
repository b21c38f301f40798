#pragma once
// Runs one job: its uploaded files sorted by kind into the pipeline's request, its
// configuration (uploaded file or preset, preset keys, overrides) loaded, `run_map` into the
// job's output folder, then the zip of all products. Errors become the job's message, with
// server paths cut out.
#include <functional>
#include <string>
#include <vector>

#include "core/progress.hpp"
#include "pipeline/map_pipeline.hpp"
#include "server/job.hpp"
#include "server/job_files.hpp"

namespace livgo::server {

// The whole program's configuration is the composition root's (app/); it hands the service
// this loader so jobs read configurations exactly as `livgo map --config F --set ...` does.
struct LoadedConfig {
  pipeline::MapOptions options;
  std::string yaml;  // the effective configuration, echoed into the output as livgo.yaml
};
using ConfigLoader =
    std::function<LoadedConfig(const std::string& config_file, const std::vector<std::string>& overrides)>;

struct JobOutcome {
  JobState state = JobState::failed;
  std::string error;
  std::string summary_json;
};

class JobRunner {
 public:
  JobRunner(std::string data_dir, ConfigLoader load_config, const PresetCatalog& presets);
  // percent in [0, 100), stage name. Never throws.
  using ProgressFn = std::function<void(double percent, const std::string& stage)>;
  JobOutcome run(const Job& job, const CancelToken& cancel, const ProgressFn& progress);

 private:
  JobOutcome run_checked(const Job& job, const CancelToken& cancel, const ProgressFn& progress);
  std::string data_dir_;
  ConfigLoader load_config_;
  const PresetCatalog& presets_;
};

}  // namespace livgo::server
