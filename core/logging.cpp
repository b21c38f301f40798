#include "core/logging.hpp"

#include <spdlog/details/os.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <map>
#include <mutex>
#include <string>

#include "core/error.hpp"

namespace livgo {

LogLevel parse_log_level(std::string_view text) {
  if (text == "trace") return LogLevel::trace;
  if (text == "debug") return LogLevel::debug;
  if (text == "info") return LogLevel::info;
  if (text == "warn" || text == "warning") return LogLevel::warn;
  if (text == "error") return LogLevel::error;
  if (text == "off") return LogLevel::off;
  throw Error("unknown log level '" + std::string(text) +
              "' (expected trace, debug, info, warn, error or off)");
}

namespace {
spdlog::level::level_enum to_spdlog(LogLevel level) {
  switch (level) {
    case LogLevel::trace: return spdlog::level::trace;
    case LogLevel::debug: return spdlog::level::debug;
    case LogLevel::info: return spdlog::level::info;
    case LogLevel::warn: return spdlog::level::warn;
    case LogLevel::error: return spdlog::level::err;
    case LogLevel::off: return spdlog::level::off;
  }
  return spdlog::level::info;
}
}  // namespace

std::string scrub_paths(std::string text, const std::vector<std::string>& strings) {
  std::vector<std::string> sorted = strings;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  for (const auto& p : sorted) {
    if (p.empty()) continue;
    for (size_t pos; (pos = text.find(p)) != std::string::npos;) text.erase(pos, p.size());
  }
  return text;
}

struct ThreadLogFile::Route {
  std::ofstream out;
  std::vector<std::string> scrub;
};

namespace {

// Lines by the logging thread to that thread's files. Logging is process-wide by nature
// (spdlog's default logger), hence this one shared sink.
class ThreadRouterSink : public spdlog::sinks::base_sink<std::mutex> {
 public:
  void add(size_t thread, ThreadLogFile::Route* route) {
    std::lock_guard lock(mutex_);
    routes_.emplace(thread, route);
  }
  void remove(ThreadLogFile::Route* route) {
    std::lock_guard lock(mutex_);
    for (auto it = routes_.begin(); it != routes_.end();) it = it->second == route ? routes_.erase(it) : std::next(it);
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    const auto [begin, end] = routes_.equal_range(msg.thread_id);
    if (begin == end) return;
    const std::time_t t = std::chrono::system_clock::to_time_t(msg.time);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &tm);
    const auto level = spdlog::level::to_string_view(msg.level);
    const std::string text(msg.payload.data(), msg.payload.size());
    for (auto it = begin; it != end; ++it) {
      it->second->out << stamp << " [" << std::string(level.data(), level.size()) << "] "
                      << scrub_paths(text, it->second->scrub) << '\n';
      it->second->out.flush();  // the server tails job logs while the job runs
    }
  }
  void flush_() override {}

 private:
  std::multimap<size_t, ThreadLogFile::Route*> routes_;
};

std::shared_ptr<ThreadRouterSink> thread_router() {
  static const auto router = std::make_shared<ThreadRouterSink>();
  return router;
}

void attach_thread_router(spdlog::logger& logger) {
  auto& sinks = logger.sinks();
  const auto router = thread_router();
  if (std::find(sinks.begin(), sinks.end(), router) == sinks.end()) sinks.push_back(router);
}

}  // namespace

ThreadLogFile::ThreadLogFile(const std::string& path, std::vector<std::string> scrub, bool append)
    : route_(std::make_unique<Route>()) {
  route_->out.open(path, append ? std::ios::app : std::ios::trunc);
  if (!route_->out) throw Error(path + ": cannot write the log file");
  route_->scrub = std::move(scrub);
  attach_thread_router(*spdlog::default_logger());
  thread_router()->add(spdlog::details::os::thread_id(), route_.get());
}

ThreadLogFile::~ThreadLogFile() { thread_router()->remove(route_.get()); }

void setup_logging(LogLevel level) {
  spdlog::drop("livgo");  // calling twice (tests, server restarts) must not throw
  auto logger = spdlog::stderr_color_mt("livgo");
  logger->set_pattern("%^[%l]%$ %v");
  // The level is the console's: run and job logs keep info lines even under --log-level warn.
  logger->sinks().front()->set_level(to_spdlog(level));
  attach_thread_router(*logger);
  spdlog::set_default_logger(logger);
  spdlog::set_level(std::min(to_spdlog(level), spdlog::level::info));
}

}  // namespace livgo
