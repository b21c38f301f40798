#pragma once
// Logging goes through spdlog's default logger so every module and the server share one sink
// configuration. Library code only logs; the CLI and the server choose level and destination.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace livgo {

enum class LogLevel { trace, debug, info, warn, error, off };

// Parses "trace|debug|info|warn|error|off"; throws livgo::Error on anything else.
LogLevel parse_log_level(std::string_view text);

// Sends log lines to stderr, with colour when stderr is a terminal.
void setup_logging(LogLevel level);

// While alive, also writes the lines that the constructing thread logs through the default
// logger to a file ("2026-12-15T03:44:01Z [info] ..."), with every `scrub` string cut out: a
// run's own log (run.log, a server job's job.log) while other threads log at the same time.
// One routing sink, attached to the default logger by setup_logging (or by the first
// ThreadLogFile when setup_logging was never called, as in tests), serves them all, so no
// thread changes the logger's sinks while others log. Throws livgo::Error naming the file.
class ThreadLogFile {
 public:
  explicit ThreadLogFile(const std::string& path, std::vector<std::string> scrub = {},
                         bool append = false);
  ~ThreadLogFile();
  ThreadLogFile(const ThreadLogFile&) = delete;
  ThreadLogFile& operator=(const ThreadLogFile&) = delete;

  struct Route;  // the file and its scrub list (defined in logging.cpp)

 private:
  std::unique_ptr<Route> route_;
};

// `text` with every occurrence of each string removed (longest first).
std::string scrub_paths(std::string text, const std::vector<std::string>& strings);

}  // namespace livgo
