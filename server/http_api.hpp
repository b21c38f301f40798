#pragma once
// The HTTP API's routes (NodeODM-like: jobs with numeric status codes, monotonic progress,
// outputs as named assets). Internal to the service; httplib stays out of this header.
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "server/job_files.hpp"
#include "server/job_store.hpp"
#include "server/service.hpp"
#include "server/worker_pool.hpp"

namespace httplib {
class Server;
}

namespace livgo::server {

struct ApiMetrics {
  std::atomic<unsigned long long> upload_bytes{0};
  std::mutex mutex;
  std::map<int, unsigned long long> responses_by_status;
};

struct ApiContext {
  const ServiceOptions& options;
  JobStore& store;
  WorkerPool& pool;
  const PresetCatalog& presets;
  ApiMetrics& metrics;
  // Cancels (and waits for) a running job, then removes its folder and row. False on timeout.
  std::function<bool(const std::string& id)> remove_job;
  std::shared_ptr<void> routes;  // set by install_routes: the handlers' state, kept alive here
};

void install_routes(httplib::Server& server, ApiContext& context);

}  // namespace livgo::server
