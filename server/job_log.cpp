#include "server/job_log.hpp"

#include <spdlog/details/os.h>

#include <algorithm>
#include <chrono>
#include <ctime>

namespace livgo::server {

std::string scrub_paths(std::string text, const std::vector<std::string>& prefixes) {
  std::vector<std::string> sorted = prefixes;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  for (const auto& p : sorted) {
    if (p.empty()) continue;
    for (size_t pos; (pos = text.find(p)) != std::string::npos;) text.erase(pos, p.size());
  }
  return text;
}

void JobLogRouter::begin_job(const std::string& log_path, std::vector<std::string> scrub) {
  auto route = std::make_unique<Route>();
  route->out.open(log_path, std::ios::app);
  route->scrub = std::move(scrub);
  std::lock_guard lock(mutex_);
  routes_[spdlog::details::os::thread_id()] = std::move(route);
}

void JobLogRouter::end_job() {
  std::lock_guard lock(mutex_);
  routes_.erase(spdlog::details::os::thread_id());
}

void JobLogRouter::sink_it_(const spdlog::details::log_msg& msg) {
  const auto it = routes_.find(msg.thread_id);
  if (it == routes_.end()) return;
  const std::time_t t = std::chrono::system_clock::to_time_t(msg.time);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &tm);
  const auto level = spdlog::level::to_string_view(msg.level);
  const std::string text(msg.payload.data(), msg.payload.size());
  it->second->out << stamp << " [" << std::string(level.data(), level.size()) << "] "
                  << scrub_paths(text, it->second->scrub) << '\n';
  it->second->out.flush();  // the API tails this file while the job runs
}

void JobLogRouter::flush_() {
  for (auto& [id, route] : routes_) route->out.flush();
}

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
