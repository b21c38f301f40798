#include "server/service.hpp"

#include <arpa/inet.h>
#include <httplib.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <condition_variable>
#include <filesystem>
#include <thread>

#include "core/error.hpp"
#include "server/http_api.hpp"

namespace fs = std::filesystem;

namespace livgo::server {

bool is_loopback_address(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr addr{};
  return inet_pton(AF_INET, host.c_str(), &addr) == 1 && (ntohl(addr.s_addr) >> 24) == 127;
}

struct Service::Impl {
  Impl(ServiceOptions o, ConfigLoader load_config)
      : options(std::move(o)),
        store((prepare_data_dir(options), options.data_dir + "/jobs.sqlite")),
        presets(options.config_dir),
        runner(options.data_dir, std::move(load_config), presets),
        pool(store, runner, options.workers),
        context{options, store, pool, presets, metrics, [this](const std::string& id) { return remove_job(id); }, {}} {
    server.new_task_queue = [n = options.http_threads] { return new httplib::ThreadPool(n); };
    // Small JSON replies go out in two writes (headers, body): without NODELAY, Nagle and the
    // client's delayed ACK hold the second for 40 ms.
    server.set_tcp_nodelay(true);
    server.set_keep_alive_max_count(1000);
    server.set_keep_alive_timeout(10);
    server.set_read_timeout(60);
    server.set_write_timeout(60);
    install_routes(server, context);
    janitor = std::thread([this] { janitor_loop(); });
  }

  ~Impl() {
    {
      std::lock_guard lock(janitor_mutex);
      stopping = true;
    }
    janitor_wake.notify_all();
    if (janitor.joinable()) janitor.join();
    server.stop();
    pool.stop();
  }

  static void prepare_data_dir(const ServiceOptions& o) {
    if (o.data_dir.empty()) throw Error("serve: --data FOLDER is required");
    if (o.token.empty() && !is_loopback_address(o.bind)) {
      throw Error("serve: binding " + o.bind + " needs a token (--token or LIVGO_TOKEN); without one only "
                  "loopback addresses are allowed");
    }
    std::error_code ec;
    fs::create_directories(o.data_dir + "/jobs", ec);
    if (!ec) fs::create_directories(o.data_dir + "/incoming", ec);
    if (ec) throw Error(o.data_dir + ": cannot create the data folder: " + ec.message());
    // Uploads cut off by a crash are never committed: drop them.
    for (const auto& e : fs::directory_iterator(o.data_dir + "/incoming", ec)) fs::remove_all(e.path(), ec);
  }

  bool remove_job(const std::string& id) {
    if (pool.cancel(id) && !pool.wait_stopped(id, 30.0)) return false;
    std::error_code ec;
    fs::remove_all(JobPaths(options.data_dir, id).dir, ec);
    store.remove(id);
    return true;
  }

  size_t remove_expired() {
    const double now = unix_now();
    const double cutoff = options.retention_hours > 0 ? now - options.retention_hours * 3600.0 : 0.0;
    const double upload_cutoff = now - options.upload_expiry_hours * 3600.0;
    size_t n = 0;
    for (const auto& id : store.expired(cutoff, upload_cutoff)) {
      if (remove_job(id)) ++n;
    }
    if (n) spdlog::info("janitor: removed {} expired job(s)", n);
    return n;
  }

  void janitor_loop() {
    std::unique_lock lock(janitor_mutex);
    while (!stopping) {
      lock.unlock();
      try {
        remove_expired();
      } catch (const std::exception& e) {
        spdlog::error("janitor: {}", e.what());
      }
      lock.lock();
      janitor_wake.wait_for(lock, std::chrono::seconds(60), [this] { return stopping; });
    }
  }

  ServiceOptions options;
  JobStore store;
  PresetCatalog presets;
  JobRunner runner;
  WorkerPool pool;
  ApiMetrics metrics;
  ApiContext context;
  httplib::Server server;
  std::mutex janitor_mutex;
  std::condition_variable janitor_wake;
  bool stopping = false;
  std::thread janitor;
};

Service::Service(ServiceOptions options, ConfigLoader load_config) {
  const size_t requeued = [&] {
    impl_ = std::make_unique<Impl>(std::move(options), std::move(load_config));
    return impl_->store.requeue_interrupted();
  }();
  if (requeued) spdlog::info("{} job(s) interrupted by the last shutdown are queued again", requeued);
  impl_->pool.start();
}

Service::~Service() = default;

int Service::bind() {
  const auto& o = impl_->options;
  const int port = o.port == 0 ? impl_->server.bind_to_any_port(o.bind) : (impl_->server.bind_to_port(o.bind, o.port) ? o.port : -1);
  if (port <= 0) throw Error("serve: cannot listen on " + o.bind + ":" + std::to_string(o.port));
  return port;
}

void Service::run() { impl_->server.listen_after_bind(); }

void Service::stop() { impl_->server.stop(); }

size_t Service::remove_expired() { return impl_->remove_expired(); }

}  // namespace livgo::server
