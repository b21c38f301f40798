#pragma once
// A mapping job as the service keeps it: what was uploaded, how to run it, and where it is.
// Status codes follow NodeODM's (queued 10, running 20, failed 30, completed 40, canceled 50);
// `uploading` (0) is a job whose files are still arriving through the resumable upload.
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace livgo::server {

enum class JobState { uploading = 0, queued = 10, running = 20, failed = 30, completed = 40, canceled = 50 };

std::string_view state_name(JobState s);
std::optional<JobState> state_from_code(int code);
bool is_finished(JobState s);

struct InputFile {
  std::string name;  // sanitised file name inside the job's inputs folder
  unsigned long long size = 0;
};

// How the job was asked for: the pipeline's inputs come from these.
struct JobRequest {
  std::vector<InputFile> files;
  bool has_config = false;              // an uploaded YAML, kept as the job's config.yaml
  std::string preset;                   // a preset name (see PresetCatalog)
  std::vector<std::string> overrides;   // `key=value`, applied last
};

struct Job {
  std::string id;
  long long seq = 0;  // queue order
  std::string name;
  JobState state = JobState::queued;
  double progress = 0.0;  // percent, never decreasing within a run
  std::string stage;
  // Unix seconds; 0 when not reached.
  double created_at = 0.0, started_at = 0.0, finished_at = 0.0;
  std::string error;
  JobRequest request;
  std::string summary_json;  // the pipeline's summary of a completed run, as JSON text
  int attempts = 0;          // runs started (a crash or restart runs the job again)
};

// The API's view of a job (`now` for ETA and running timings).
nlohmann::json to_json(const Job& job, double now);
nlohmann::json to_json(const JobRequest& request);
JobRequest request_from_json(const nlohmann::json& j);

// "2026-12-15T03:40:00Z"; null for 0.
nlohmann::json iso_time(double unix_seconds);
double unix_now();

}  // namespace livgo::server
