#pragma once
// A real `livgo serve` process on loopback for the service's integration tests: started on a
// free port (--port 0 --port-file), stopped with SIGTERM or killed with SIGKILL (a crash).
#include <httplib.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace livgo::test {

class ServerProcess {
 public:
  ServerProcess(const std::string& data_dir, std::vector<std::string> extra = {}) : data_dir_(data_dir) {
    signal(SIGPIPE, SIG_IGN);  // the server may close a connection under an upload it refused
    std::filesystem::create_directories(data_dir);
    const std::string port_file = data_dir + "/port";
    std::filesystem::remove(port_file);
    std::vector<std::string> args = {std::string(LIVGO_BINARY_DIR) + "/livgo", "serve", "--data", data_dir,
                                     "--port", "0", "--port-file", port_file};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    const std::string log = data_dir + "/server.log";
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    for (int i = 0; i < 300 && pid_ > 0 && port_ == 0; ++i) {
      std::ifstream in(port_file);
      if (!(in >> port_)) port_ = 0;
      if (port_ == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  ~ServerProcess() { stop(SIGTERM); }

  bool ok() const { return pid_ > 0 && port_ > 0; }
  int port() const { return port_; }
  std::string log() const {
    std::ifstream in(data_dir_ + "/server.log");
    return {std::istreambuf_iterator<char>(in), {}};
  }
  httplib::Client client(const std::string& token = "") const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(120);
    c.set_write_timeout(120);
    if (!token.empty()) c.set_bearer_token_auth(token);
    return c;
  }
  // Returns the exit status (or -1).
  int stop(int sig) {
    if (pid_ <= 0) return -1;
    kill(pid_, sig);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  std::string data_dir_;
  pid_t pid_ = -1;
  int port_ = 0;
};

inline nlohmann::json json_of(const httplib::Result& r) {
  if (!r) return nullptr;
  return nlohmann::json::parse(r->body, nullptr, false);
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace livgo::test
