// `livgo serve --data DIR [--bind ADDR] [--port N] [--token T] [--workers N] ...`: the mapping
// service (HTTP API + web UI) until SIGINT/SIGTERM. Running jobs interrupted by the stop are
// queued again at the next start.
#include <signal.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/program_options.hpp"
#include "app/signal_watcher.hpp"
#include "core/error.hpp"
#include "server/service.hpp"

#ifndef LIVGO_VERSION
#define LIVGO_VERSION "unknown"
#endif
#ifndef LIVGO_DEFAULT_WEB_DIR
#define LIVGO_DEFAULT_WEB_DIR ""
#endif
#ifndef LIVGO_DEFAULT_CONFIG_DIR
#define LIVGO_DEFAULT_CONFIG_DIR ""
#endif

namespace livgo::cli {

namespace {
struct ServeArgs {
  server::ServiceOptions service;
  std::string port_file;
  double max_upload_mb = 65536;
};

void write_port_file(const std::string& path, int port) {
  const std::string tmp = path + ".part";
  {
    std::ofstream out(tmp);
    out << port << "\n";
    if (!out) throw Error(path + ": cannot write the port file");
  }
  std::filesystem::rename(tmp, path);
}
}  // namespace

void register_serve_command(CLI::App& app) {
  auto args = std::make_shared<ServeArgs>();
  args->service.web_dir = LIVGO_DEFAULT_WEB_DIR;
  args->service.config_dir = LIVGO_DEFAULT_CONFIG_DIR;
  auto& o = args->service;
  auto* cmd = app.add_subcommand("serve", "Run the mapping service: HTTP API, job queue and web viewer");
  cmd->add_option("--data", o.data_dir, "folder for the job database, uploads and products (created)")->required();
  cmd->add_option("--bind", o.bind, "address to listen on; anything but loopback needs --token")->capture_default_str();
  cmd->add_option("--port", o.port, "TCP port (0: any free port; see --port-file)")->capture_default_str();
  cmd->add_option("--port-file", args->port_file, "write the port to this file once listening");
  cmd->add_option("--token", o.token, "bearer token every API call must carry (default: $LIVGO_TOKEN)");
  cmd->add_option("--workers", o.workers, "jobs run at once")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--http-threads", o.http_threads, "connections served at once")
      ->capture_default_str()->check(CLI::Range(2, 1024));
  cmd->add_option("--max-upload-mb", args->max_upload_mb, "size limit of one job's uploaded files, MiB")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--retention-hours", o.retention_hours, "remove finished jobs after this long (0: never)")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--web", o.web_dir, "folder of the built web UI")->capture_default_str();
  cmd->add_option("--presets", o.config_dir, "folder of preset configurations")->capture_default_str();
  cmd->callback([args] {
    auto& options = args->service;
    if (options.token.empty()) {
      if (const char* env = std::getenv("LIVGO_TOKEN")) options.token = env;
    }
    options.max_upload_bytes = static_cast<unsigned long long>(args->max_upload_mb * 1024.0 * 1024.0);
    options.version = LIVGO_VERSION;

    signal(SIGPIPE, SIG_IGN);  // a client gone mid-download is not fatal
    // Before the service starts its threads, so that they leave the signals to the watcher.
    std::atomic<server::Service*> running{nullptr};
    std::atomic<bool> stop_requested{false};
    SignalWatcher signals([&](int) {
      stop_requested = true;
      if (server::Service* s = running.load()) {
        spdlog::info("serve: stopping (running jobs are queued again at the next start)");
        s->stop();
      }
    });
    server::Service service(options, [](const std::string& file, const std::vector<std::string>& overrides) {
      ProgramOptions program = load_program_options(file, overrides);
      return server::LoadedConfig{program.map, to_yaml(program)};
    });
    const int port = service.bind();
    running = &service;
    if (stop_requested) return;  // a signal during start-up
    if (!args->port_file.empty()) write_port_file(args->port_file, port);
    std::printf("livgo serve: listening on http://%s:%d (data %s, %zu worker(s)%s)\n", options.bind.c_str(), port,
                options.data_dir.c_str(), options.workers, options.token.empty() ? ", no token" : ", token required");
    std::fflush(stdout);
    service.run();
    running = nullptr;  // the watcher outlives the service
  });
}

}  // namespace livgo::cli
