#include "sim/timeline.hpp"

#include <algorithm>

namespace livgo::sim {

void TimelineBuilder::sample(const std::string& event, double t, bool active) {
  Open& o = open_[event];
  if (active && !o.active) {
    o.active = true;
    o.start = t;
  } else if (!active && o.active) {
    o.active = false;
    done_.push_back({event, o.start, t});
  }
}

std::vector<TimelineInterval> TimelineBuilder::finish(double end_time_s) {
  for (auto& [event, o] : open_) {
    if (o.active) done_.push_back({event, o.start, end_time_s});
    o.active = false;
  }
  std::sort(done_.begin(), done_.end(), [](const auto& a, const auto& b) {
    return a.start_s != b.start_s ? a.start_s < b.start_s : a.event < b.event;
  });
  return done_;
}

}  // namespace livgo::sim
