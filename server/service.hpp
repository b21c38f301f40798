#pragma once
// `livgo serve`: the mapping service. Owns the job store, the worker pool, the HTTP API and the
// janitor that removes expired jobs. HTTP details stay in the .cpp files.
#include <memory>
#include <string>

#include "server/job_runner.hpp"

namespace livgo::server {

struct ServiceOptions {
  std::string data_dir;            // job database and job folders (created)
  std::string bind = "127.0.0.1";  // anything but loopback requires a token
  int port = 8780;                 // 0: any free port
  std::string token;               // bearer token; empty: no authentication (loopback only)
  size_t workers = 1;
  size_t http_threads = 64;        // concurrent connections served at once
  unsigned long long max_upload_bytes = 64ULL << 30;  // per job, all files together
  double retention_hours = 168.0;  // finished jobs older than this are removed (0: keep all)
  double upload_expiry_hours = 24.0;  // resumable uploads never committed
  std::string web_dir;             // the built web UI (empty or missing: API only)
  std::string config_dir;          // presets: config/*.yaml and config/presets/*.yaml
  std::string version;
};

class Service {
 public:
  // Opens the data folder and the job store, re-queues jobs a crash left running and starts the
  // workers. Throws livgo::Error (unwritable folder, non-loopback bind without a token).
  Service(ServiceOptions options, ConfigLoader load_config);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  // Binds the socket; returns the port (useful with port 0). Throws livgo::Error.
  int bind();
  // Serves until stop() (from another thread or a signal handler thread).
  void run();
  void stop();

  // Removes expired jobs now (the janitor also does it every minute); returns how many.
  size_t remove_expired();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

bool is_loopback_address(const std::string& host);

}  // namespace livgo::server
