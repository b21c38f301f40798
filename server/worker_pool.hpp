#pragma once
// N worker threads taking queued jobs in queue order from the store and running them; cancel
// through each running job's token. Stopping the pool (server shutdown) interrupts running
// jobs and puts them back in the queue, so the next start runs them again.
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/job_runner.hpp"
#include "server/job_store.hpp"

namespace livgo::server {

struct WorkerStats {
  std::atomic<double> processing_seconds{0.0};  // finished runs, summed
  std::atomic<unsigned long long> runs_completed{0}, runs_failed{0}, runs_canceled{0};
};

class WorkerPool {
 public:
  // Threads start with start(), so a caller can repair the store (re-queue interrupted jobs) first.
  WorkerPool(JobStore& store, JobRunner& runner, size_t workers);
  void start();
  ~WorkerPool();  // stop()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void notify();  // a job was queued
  // Sets the token of a running job; false if it is not running here.
  bool cancel(const std::string& id);
  // Waits until the job is no longer running here; false on timeout.
  bool wait_stopped(const std::string& id, double timeout_s);
  size_t running() const;
  size_t workers() const { return workers_; }
  const WorkerStats& stats() const { return stats_; }
  void stop();

 private:
  void loop();
  JobStore& store_;
  JobRunner& runner_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, stopped_;
  std::map<std::string, std::shared_ptr<CancelToken>> running_;
  bool stopping_ = false;
  WorkerStats stats_;
  size_t workers_;
  std::vector<std::thread> threads_;
};

}  // namespace livgo::server
