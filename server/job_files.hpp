#pragma once
// Where a job's files live, which names an upload may use, what each input file is, and the
// products a job offers for download.
//
// DATA/jobs/ID/inputs/NAME   uploaded logs (sanitised names)
// DATA/jobs/ID/config.yaml   the uploaded configuration, if any
// DATA/jobs/ID/output/       the pipeline's output folder (appears complete, see StagedFolder)
// DATA/jobs/ID/all.zip       every product in one archive
// DATA/jobs/ID/job.log       the run's log lines
// DATA/incoming/ID/          an upload in progress (moved into jobs/ when complete)
#include <optional>
#include <string>
#include <vector>

namespace livgo::server {

struct JobPaths {
  JobPaths(const std::string& data_dir, const std::string& id);
  std::string data, dir, inputs, output, config, zip, log;
  // What to cut out of anything users read (messages, logs, stats.json): the server's folders,
  // so job files appear by their own names.
  std::vector<std::string> server_prefixes() const { return {inputs + "/", dir + "/", data + "/"}; }
};

// The upload's file name if it is safe to store as is: 1-128 characters of letters, digits,
// '.', '-', '_' and '+', not starting with '.'; a name with a path separator or '..' is refused
// (not silently rewritten: the client should know). Nullopt when refused.
std::optional<std::string> sanitize_file_name(const std::string& name);

enum class InputKind { rosbag, rinex_obs, rinex_nav, ubx, unknown };
const char* kind_name(InputKind k);
// By content: the bag magic, the RINEX header's type field, the UBX sync bytes.
InputKind detect_input_kind(const std::string& path);

struct Asset {
  std::string name;
  unsigned long long size = 0;
  std::string type;  // MIME type
  std::string path;  // on disk (never sent to clients)
};
// The output folder's files, then all.zip and job.log when they exist.
std::vector<Asset> list_assets(const JobPaths& paths);
std::string mime_type(const std::string& name);

// Writes every file of `folder` into `zip_path` (through a temporary file; PLY and already
// compressed files stored, text deflated). Throws livgo::Error on failure.
void write_zip(const std::string& folder, const std::string& zip_path);

// Presets a job may name: full configurations (config/NAME.yaml) that replace an uploaded
// config, and partial ones (config/presets/NAME.yaml) whose keys become overrides.
class PresetCatalog {
 public:
  explicit PresetCatalog(std::string config_dir);
  std::vector<std::string> names() const;
  struct Preset {
    std::string path;
    bool partial = false;
  };
  std::optional<Preset> find(const std::string& name) const;

 private:
  std::string dir_;
};

// A partial preset's scalar leaves as `section.key=value` overrides. Throws livgo::Error.
std::vector<std::string> flatten_yaml(const std::string& path);

}  // namespace livgo::server
