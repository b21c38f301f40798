#pragma once
// A real `livgo serve` process on loopback for the service's integration tests: started on a
// free port (--port 0 --port-file), stopped with SIGTERM or killed with SIGKILL (a crash).
#include <httplib.h>
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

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
    const std::string log = data_dir + "/server.log";
    pid_ = fork();
    if (pid_ == 0) {
      // A test process that dies (a crash, a timeout) takes its server with it.
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      execv(argv[0], argv.data());
      _exit(127);
    }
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

// Sends raw request bytes and returns the raw reply ("" on timeout), for what httplib's client
// would not send.
inline std::string raw_request(int port, const std::string& request, int timeout_s = 5) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  timeval tv{timeout_s, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string reply;
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      send(fd, request.data(), request.size(), 0) == static_cast<ssize_t>(request.size())) {
    char buf[4096];
    for (ssize_t n; (n = recv(fd, buf, sizeof buf, 0)) > 0;) reply.append(buf, static_cast<size_t>(n));
  }
  close(fd);
  return reply;
}

inline nlohmann::json json_of(const httplib::Result& r) {
  if (!r) return nullptr;
  return nlohmann::json::parse(r->body, nullptr, false);
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace livgo::test
