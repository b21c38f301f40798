#pragma once
// Each job's log lines into its own job.log: an spdlog sink on the shared default logger that
// routes a line by the thread that logged it (a worker runs one job at a time on its own
// thread). Server paths are cut out of the lines, since users read the log over the API.
#include <spdlog/sinks/base_sink.h>

#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace livgo::server {

class JobLogRouter : public spdlog::sinks::base_sink<std::mutex> {
 public:
  // Routes this thread's lines to `log_path` (appending) until end_job(); `scrub` prefixes
  // are removed from every line.
  void begin_job(const std::string& log_path, std::vector<std::string> scrub);
  void end_job();

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override;
  void flush_() override;

 private:
  struct Route {
    std::ofstream out;
    std::vector<std::string> scrub;
  };
  std::map<size_t, std::unique_ptr<Route>> routes_;  // by OS thread id
};

// Removes every occurrence of each prefix (longest first) from `text`.
std::string scrub_paths(std::string text, const std::vector<std::string>& prefixes);

// Lines [since, since + max) of a log file, and the index after the last one returned.
struct LogSlice {
  std::vector<std::string> lines;
  size_t next = 0;
};
LogSlice read_log_lines(const std::string& path, size_t since, size_t max_lines);

}  // namespace livgo::server
