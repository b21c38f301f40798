#include "server/worker_pool.hpp"

#include <spdlog/spdlog.h>

namespace livgo::server {

WorkerPool::WorkerPool(JobStore& store, JobRunner& runner, size_t workers)
    : store_(store), runner_(runner), workers_(std::max<size_t>(1, workers)) {}

void WorkerPool::start() {
  std::lock_guard lock(mutex_);
  if (!threads_.empty() || stopping_) return;
  for (size_t i = 0; i < workers_; ++i) threads_.emplace_back([this] { loop(); });
}

WorkerPool::~WorkerPool() { stop(); }

void WorkerPool::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    for (auto& [id, token] : running_) token->cancel();
  }
  wake_.notify_all();
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

void WorkerPool::notify() { wake_.notify_one(); }

bool WorkerPool::cancel(const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto it = running_.find(id);
  if (it == running_.end()) return false;
  it->second->cancel();
  return true;
}

bool WorkerPool::wait_stopped(const std::string& id, double timeout_s) {
  std::unique_lock lock(mutex_);
  return stopped_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                           [&] { return running_.count(id) == 0; });
}

size_t WorkerPool::running() const {
  std::lock_guard lock(mutex_);
  return running_.size();
}

void WorkerPool::loop() {
  for (;;) {
    std::optional<Job> job;
    auto token = std::make_shared<CancelToken>();
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] {
        if (stopping_) return true;
        job = store_.claim_next(unix_now());
        return job.has_value();
      });
      if (stopping_) return;  // checked before claiming: nothing claimed
      running_[job->id] = token;
    }
    spdlog::info("worker: job {} started", job->id);
    const double started = unix_now();
    const auto outcome = runner_.run(*job, *token, [&](double percent, const std::string& stage) {
      store_.set_progress(job->id, percent, stage);
    });
    bool shutting_down;
    {
      std::lock_guard lock(mutex_);
      shutting_down = stopping_;
    }
    // Workers finish concurrently: add by compare-and-swap (no fetch_add for double in C++17).
    const double seconds = unix_now() - started;
    for (double total = stats_.processing_seconds.load();
         !stats_.processing_seconds.compare_exchange_weak(total, total + seconds);) {
    }
    if (shutting_down && outcome.state == JobState::canceled) {
      // Interrupted by the shutdown, not by a user: run again on the next start.
      spdlog::info("worker: job {} interrupted by shutdown, back in the queue", job->id);
    } else {
      store_.finish(job->id, outcome.state, outcome.error, outcome.summary_json, unix_now());
      auto& counter = outcome.state == JobState::completed ? stats_.runs_completed
                      : outcome.state == JobState::canceled ? stats_.runs_canceled
                                                             : stats_.runs_failed;
      ++counter;
      spdlog::info("worker: job {} {}", job->id, state_name(outcome.state));
    }
    {
      std::lock_guard lock(mutex_);
      running_.erase(job->id);
    }
    stopped_.notify_all();
  }
}

}  // namespace livgo::server
