#include "server/job.hpp"

#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>

namespace livgo::server {

std::string_view state_name(JobState s) {
  switch (s) {
    case JobState::uploading: return "uploading";
    case JobState::queued: return "queued";
    case JobState::running: return "running";
    case JobState::failed: return "failed";
    case JobState::completed: return "completed";
    case JobState::canceled: return "canceled";
  }
  return "unknown";
}

std::optional<JobState> state_from_code(int code) {
  for (JobState s : {JobState::uploading, JobState::queued, JobState::running, JobState::failed,
                     JobState::completed, JobState::canceled}) {
    if (static_cast<int>(s) == code) return s;
  }
  return std::nullopt;
}

bool is_finished(JobState s) {
  return s == JobState::failed || s == JobState::completed || s == JobState::canceled;
}

double unix_now() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

nlohmann::json iso_time(double unix_seconds) {
  if (unix_seconds <= 0) return nullptr;
  const std::time_t t = static_cast<std::time_t>(unix_seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return std::string(buf);
}

nlohmann::json to_json(const JobRequest& request) {
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : request.files) files.push_back({{"name", f.name}, {"size", f.size}});
  return {{"files", files},
          {"has_config", request.has_config},
          {"preset", request.preset},
          {"overrides", request.overrides}};
}

JobRequest request_from_json(const nlohmann::json& j) {
  // A damaged row must not stop the server: entries of the wrong type are skipped.
  JobRequest r;
  if (!j.is_object()) return r;
  const auto files = j.find("files");
  if (files != j.end() && files->is_array()) {
    for (const auto& f : *files) {
      if (!f.is_object() || !f.contains("name") || !f["name"].is_string()) continue;
      const auto size = f.find("size");
      r.files.push_back({f["name"].get<std::string>(),
                         size != f.end() && size->is_number_unsigned() ? size->get<unsigned long long>() : 0ULL});
    }
  }
  if (j.contains("has_config") && j["has_config"].is_boolean()) r.has_config = j["has_config"];
  if (j.contains("preset") && j["preset"].is_string()) r.preset = j["preset"];
  const auto overrides = j.find("overrides");
  if (overrides != j.end() && overrides->is_array()) {
    for (const auto& o : *overrides) {
      if (o.is_string()) r.overrides.push_back(o);
    }
  }
  return r;
}

nlohmann::json to_json(const Job& job, double now) {
  nlohmann::json eta = nullptr;
  const double end = job.finished_at > 0 ? job.finished_at : now;
  const double processing = job.started_at > 0 ? std::max(0.0, end - job.started_at) : 0.0;
  // Linear extrapolation of this run's rate; not shown before 1 % (too noisy).
  if (job.state == JobState::running && job.progress >= 1.0 && job.progress < 100.0) {
    eta = processing * (100.0 - job.progress) / job.progress;
  }
  const double queued_until = job.started_at > 0 ? job.started_at : (is_finished(job.state) ? job.finished_at : now);
  nlohmann::json out = {
      {"id", job.id},
      {"name", job.name},
      {"status", {{"code", static_cast<int>(job.state)}, {"name", state_name(job.state)}}},
      {"progress", job.progress},
      {"stage", job.stage},
      {"eta_s", eta},
      {"created_at", iso_time(job.created_at)},
      {"started_at", iso_time(job.started_at)},
      {"finished_at", iso_time(job.finished_at)},
      {"timings",
       {{"queued_s", std::max(0.0, queued_until - job.created_at)}, {"processing_s", processing}}},
      {"error", job.error.empty() ? nlohmann::json(nullptr) : nlohmann::json(job.error)},
      {"attempts", job.attempts},
      {"files", to_json(job.request)["files"]},
      {"preset", job.request.preset},
      {"overrides", job.request.overrides},
  };
  if (!job.summary_json.empty()) {
    out["summary"] = nlohmann::json::parse(job.summary_json, nullptr, false);
  }
  return out;
}

}  // namespace livgo::server
