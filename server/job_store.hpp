#pragma once
// The persistent job table: SQLite in WAL mode under the data folder, with every job also kept
// in memory so status polls never touch the disk. Writes go through to SQLite at once, except
// progress, which is written when it moved by a percent or a stage changed (a crash loses at
// most that much). Thread-safe.
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "server/job.hpp"

struct sqlite3;

namespace livgo::server {

class JobStore {
 public:
  // Opens or creates the database; throws livgo::Error naming the file when it cannot.
  explicit JobStore(const std::string& db_path);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  // A new job with a fresh id and the next queue position; returns it.
  Job create(std::string name, JobRequest request, JobState state, double now);
  std::optional<Job> get(const std::string& id) const;
  std::vector<Job> list() const;  // newest first

  // The oldest queued job, now running (attempts + 1, started now); none when the queue is empty.
  std::optional<Job> claim_next(double now);
  // Monotonic: a lower percent than the stored one is ignored. Only for running jobs.
  void set_progress(const std::string& id, double percent, const std::string& stage);
  void finish(const std::string& id, JobState state, const std::string& error,
              const std::string& summary_json, double now);
  // uploading/finished -> queued, progress 0 (a new run). False when the job cannot be queued.
  bool requeue(const std::string& id);
  void set_files(const std::string& id, const std::vector<InputFile>& files);
  void remove(const std::string& id);

  // At start-up: jobs left running by a crash go back to the queue (progress kept). Returns how many.
  size_t requeue_interrupted();
  // Finished jobs finished before `cutoff`, uploading ones created before `upload_cutoff`.
  std::vector<std::string> expired(double cutoff, double upload_cutoff) const;
  std::map<JobState, size_t> counts() const;
  size_t queue_length() const;

 private:
  void write(const Job& job);  // caller holds the lock
  void exec(const char* sql);
  std::string path_;
  sqlite3* db_ = nullptr;
  mutable std::mutex mutex_;
  std::map<std::string, Job> jobs_;
  std::map<std::string, double> persisted_progress_;
  long long next_seq_ = 1;
};

}  // namespace livgo::server
