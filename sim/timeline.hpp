#pragma once
// The scenario timeline: intervals during which something hard happens (GNSS outage, NLOS,
// LiDAR degeneracy, textureless or dark images). Built from per-sample flags while simulating
// and written to scenario.yaml, so tests and `livgo eval` can compare what the estimator
// detected with what really happened.
#include <map>
#include <string>
#include <vector>

namespace livgo::sim {

struct TimelineInterval {
  std::string event;
  double start_s = 0.0;  // scenario seconds
  double end_s = 0.0;
};

class TimelineBuilder {
 public:
  // Records that `event` is (or is not) happening at scenario time t; samples of one event
  // come in increasing time. An interval runs from its first active sample to the first
  // inactive one.
  void sample(const std::string& event, double t, bool active);
  std::vector<TimelineInterval> finish(double end_time_s);

 private:
  struct Open {
    bool active = false;
    double start = 0.0;
  };
  std::map<std::string, Open> open_;
  std::vector<TimelineInterval> done_;
};

}  // namespace livgo::sim
