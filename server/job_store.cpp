#include "server/job_store.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>

#include "core/error.hpp"

namespace livgo::server {

namespace {

std::string random_id() {
  std::random_device rd;
  std::uniform_int_distribution<int> hex(0, 15);
  std::string id(16, '0');
  for (auto& c : id) c = "0123456789abcdef"[hex(rd)];
  return id;
}

// Statement with RAII finalize.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql, const std::string& path) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      throw Error(path + ": " + sqlite3_errmsg(db));
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  sqlite3_stmt* get() { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
};

std::string column_text(sqlite3_stmt* s, int i) {
  const auto* t = sqlite3_column_text(s, i);
  return t ? reinterpret_cast<const char*>(t) : "";
}

}  // namespace

JobStore::JobStore(const std::string& db_path) : path_(db_path) {
  if (sqlite3_open_v2(db_path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw Error(db_path + ": cannot open the job database: " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=NORMAL");
  exec("CREATE TABLE IF NOT EXISTS jobs (id TEXT PRIMARY KEY, seq INTEGER NOT NULL, name TEXT, "
       "state INTEGER NOT NULL, progress REAL, stage TEXT, created_at REAL, started_at REAL, "
       "finished_at REAL, error TEXT, request TEXT, summary TEXT, attempts INTEGER)");
  Statement select(db_, "SELECT id, seq, name, state, progress, stage, created_at, started_at, "
                        "finished_at, error, request, summary, attempts FROM jobs", path_);
  while (sqlite3_step(select.get()) == SQLITE_ROW) {
    sqlite3_stmt* s = select.get();
    Job job;
    job.id = column_text(s, 0);
    job.seq = sqlite3_column_int64(s, 1);
    job.name = column_text(s, 2);
    const auto state = state_from_code(sqlite3_column_int(s, 3));
    if (!state) continue;  // a row from a newer version: leave it alone
    job.state = *state;
    job.progress = sqlite3_column_double(s, 4);
    job.stage = column_text(s, 5);
    job.created_at = sqlite3_column_double(s, 6);
    job.started_at = sqlite3_column_double(s, 7);
    job.finished_at = sqlite3_column_double(s, 8);
    job.error = column_text(s, 9);
    const auto request = nlohmann::json::parse(column_text(s, 10), nullptr, false);
    if (!request.is_discarded()) job.request = request_from_json(request);
    job.summary_json = column_text(s, 11);
    job.attempts = sqlite3_column_int(s, 12);
    next_seq_ = std::max(next_seq_, job.seq + 1);
    persisted_progress_[job.id] = job.progress;
    jobs_.emplace(job.id, std::move(job));
  }
}

JobStore::~JobStore() { sqlite3_close(db_); }

void JobStore::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw Error(path_ + ": " + msg);
  }
}

void JobStore::write(const Job& job) {
  Statement s(db_,
              "INSERT OR REPLACE INTO jobs (id, seq, name, state, progress, stage, created_at, "
              "started_at, finished_at, error, request, summary, attempts) "
              "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)",
              path_);
  const std::string request = to_json(job.request).dump();
  sqlite3_bind_text(s.get(), 1, job.id.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(s.get(), 2, job.seq);
  sqlite3_bind_text(s.get(), 3, job.name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int(s.get(), 4, static_cast<int>(job.state));
  sqlite3_bind_double(s.get(), 5, job.progress);
  sqlite3_bind_text(s.get(), 6, job.stage.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_double(s.get(), 7, job.created_at);
  sqlite3_bind_double(s.get(), 8, job.started_at);
  sqlite3_bind_double(s.get(), 9, job.finished_at);
  sqlite3_bind_text(s.get(), 10, job.error.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 11, request.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s.get(), 12, job.summary_json.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int(s.get(), 13, job.attempts);
  if (sqlite3_step(s.get()) != SQLITE_DONE) throw Error(path_ + ": " + sqlite3_errmsg(db_));
  persisted_progress_[job.id] = job.progress;
}

Job JobStore::create(std::string name, JobRequest request, JobState state, double now) {
  std::lock_guard lock(mutex_);
  Job job;
  do job.id = random_id();
  while (jobs_.count(job.id));
  job.seq = next_seq_++;
  job.name = std::move(name);
  job.state = state;
  job.created_at = now;
  job.request = std::move(request);
  write(job);
  jobs_[job.id] = job;
  return job;
}

std::optional<Job> JobStore::get(const std::string& id) const {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return it->second;
}

std::vector<Job> JobStore::list() const {
  std::vector<Job> out;
  {
    std::lock_guard lock(mutex_);
    out.reserve(jobs_.size());
    for (const auto& [id, job] : jobs_) out.push_back(job);
  }
  std::sort(out.begin(), out.end(), [](const Job& a, const Job& b) { return a.seq > b.seq; });
  return out;
}

std::optional<Job> JobStore::claim_next(double now) {
  std::lock_guard lock(mutex_);
  Job* next = nullptr;
  for (auto& [id, job] : jobs_) {
    if (job.state == JobState::queued && (!next || job.seq < next->seq)) next = &job;
  }
  if (!next) return std::nullopt;
  next->state = JobState::running;
  next->started_at = now;
  next->finished_at = 0;
  next->error.clear();
  ++next->attempts;
  write(*next);
  return *next;
}

void JobStore::set_progress(const std::string& id, double percent, const std::string& stage) {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end() || it->second.state != JobState::running) return;
  Job& job = it->second;
  const bool stage_changed = stage != job.stage;
  job.progress = std::max(job.progress, std::clamp(percent, 0.0, 100.0));
  job.stage = stage;
  if (stage_changed || job.progress - persisted_progress_[id] >= 1.0) write(job);
}

void JobStore::finish(const std::string& id, JobState state, const std::string& error,
                      const std::string& summary_json, double now) {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return;
  Job& job = it->second;
  job.state = state;
  job.error = error;
  job.summary_json = summary_json;
  job.finished_at = now;
  if (state == JobState::completed) {
    job.progress = 100.0;
    job.stage = "done";
  }
  write(job);
}

bool JobStore::requeue(const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  Job& job = it->second;
  if (!is_finished(job.state) && job.state != JobState::uploading) return false;
  job.state = JobState::queued;
  job.progress = 0.0;
  job.stage.clear();
  job.started_at = job.finished_at = 0.0;
  job.error.clear();
  job.summary_json.clear();
  write(job);
  return true;
}

void JobStore::set_files(const std::string& id, const std::vector<InputFile>& files) {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return;
  it->second.request.files = files;
  write(it->second);
}

void JobStore::remove(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "DELETE FROM jobs WHERE id = ?", path_);
  sqlite3_bind_text(s.get(), 1, id.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(s.get()) != SQLITE_DONE) throw Error(path_ + ": " + sqlite3_errmsg(db_));
  jobs_.erase(id);
  persisted_progress_.erase(id);
}

size_t JobStore::requeue_interrupted() {
  std::lock_guard lock(mutex_);
  size_t n = 0;
  for (auto& [id, job] : jobs_) {
    if (job.state != JobState::running) continue;
    job.state = JobState::queued;
    job.started_at = 0.0;
    write(job);
    ++n;
  }
  return n;
}

std::vector<std::string> JobStore::expired(double cutoff, double upload_cutoff) const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [id, job] : jobs_) {
    if ((is_finished(job.state) && job.finished_at < cutoff) ||
        (job.state == JobState::uploading && job.created_at < upload_cutoff)) {
      out.push_back(id);
    }
  }
  return out;
}

std::map<JobState, size_t> JobStore::counts() const {
  std::lock_guard lock(mutex_);
  std::map<JobState, size_t> out;
  for (JobState s : {JobState::uploading, JobState::queued, JobState::running, JobState::failed,
                     JobState::completed, JobState::canceled}) {
    out[s] = 0;
  }
  for (const auto& [id, job] : jobs_) ++out[job.state];
  return out;
}

size_t JobStore::queue_length() const {
  std::lock_guard lock(mutex_);
  return static_cast<size_t>(std::count_if(jobs_.begin(), jobs_.end(), [](const auto& kv) {
    return kv.second.state == JobState::queued;
  }));
}

}  // namespace livgo::server
