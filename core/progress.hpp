#pragma once
// Progress reporting and cancellation for long-running library calls (pipeline, simulator,
// solvers). The library never prints; callers (CLI, server workers) decide what to show.
#include <atomic>
#include <functional>
#include <string>
#include <string_view>

#include "core/error.hpp"

namespace livgo {

// Set from any thread; polled by the worker at safe points.
class CancelToken {
 public:
  void cancel() { cancelled_.store(true, std::memory_order_relaxed); }
  bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }
  void throw_if_cancelled() const {
    if (cancelled()) throw Cancelled();
  }

 private:
  std::atomic<bool> cancelled_{false};
};

// Receives (fraction done in [0,1], stage name). Fractions never go back: a sink may rely on
// that (the server shows progress that is monotonic by contract).
class Progress {
 public:
  using Sink = std::function<void(double fraction, std::string_view stage)>;

  Progress() = default;
  explicit Progress(Sink sink) : sink_(std::move(sink)) {}

  // Enters a stage that covers [begin, end] of the whole run; report() fractions within the
  // stage are mapped into that span.
  void begin_stage(std::string name, double begin, double end);
  // fraction_in_stage in [0,1]; values out of range are clamped, backward steps ignored.
  void report(double fraction_in_stage);
  void finish();

  double fraction() const { return last_; }
  const std::string& stage() const { return stage_; }

 private:
  Sink sink_;
  std::string stage_;
  double begin_ = 0.0;
  double end_ = 1.0;
  double last_ = 0.0;
};

}  // namespace livgo
