#pragma once
// Ctrl-C and SIGTERM for long-running commands (`map`, `serve`): blocked in the constructing
// thread, and so in every thread started after it, and taken by one thread of the watcher's
// own, which calls the handler with how many have come so far (1, 2, ...). The handler runs on
// that thread: it should only set flags or tokens, or stop a server.
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <ctime>
#include <functional>
#include <thread>

namespace livgo::cli {

class SignalWatcher {
 public:
  using Handler = std::function<void(int count)>;

  explicit SignalWatcher(Handler on_signal) : on_signal_(std::move(on_signal)) {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals_, &previous_);
    thread_ = std::thread([this] {
      const timespec wait{0, 100 * 1000 * 1000};
      int count = 0;
      while (!done_) {
        if (sigtimedwait(&signals_, nullptr, &wait) > 0) on_signal_(++count);
      }
    });
  }
  ~SignalWatcher() {
    done_ = true;
    thread_.join();
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;

 private:
  Handler on_signal_;
  sigset_t signals_{}, previous_{};
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace livgo::cli
