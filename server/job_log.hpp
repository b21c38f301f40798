#pragma once
// Reading a job's log (job.log, written through core's ThreadLogFile while the job runs) in
// slices for `GET /jobs/ID/log?since=N`.
#include <string>
#include <vector>

namespace livgo::server {

// Lines [since, since + max) of a log file, and the index after the last one returned.
struct LogSlice {
  std::vector<std::string> lines;
  size_t next = 0;
};
LogSlice read_log_lines(const std::string& path, size_t since, size_t max_lines);

}  // namespace livgo::server
