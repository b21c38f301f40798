#include "core/progress.hpp"

#include <algorithm>

namespace livgo {

void Progress::begin_stage(std::string name, double begin, double end) {
  stage_ = std::move(name);
  begin_ = std::clamp(begin, 0.0, 1.0);
  end_ = std::clamp(end, begin_, 1.0);
  report(0.0);
}

void Progress::report(double fraction_in_stage) {
  const double f = begin_ + (end_ - begin_) * std::clamp(fraction_in_stage, 0.0, 1.0);
  if (f < last_) return;
  last_ = f;
  if (sink_) sink_(last_, stage_);
}

void Progress::finish() {
  begin_ = end_ = 1.0;
  report(1.0);
}

}  // namespace livgo
