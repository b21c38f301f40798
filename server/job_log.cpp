#include "server/job_log.hpp"

#include <fstream>

namespace livgo::server {

LogSlice read_log_lines(const std::string& path, size_t since, size_t max_lines) {
  LogSlice slice;
  std::ifstream in(path);
  std::string line;
  size_t index = 0;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // a line still being written: next time
    if (index >= since && slice.lines.size() < max_lines) slice.lines.push_back(line);
    ++index;
    if (slice.lines.size() >= max_lines) break;
  }
  slice.next = since + slice.lines.size();
  if (index < since) slice.next = index;  // asked past the end
  return slice;
}

}  // namespace livgo::server
