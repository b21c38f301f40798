#pragma once
// What one input gave and what it had to leave out, for the pipeline's report and
// `livgo inspect`. Counting is the contract: nothing is dropped without a reason counted here.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace livgo::ingest {

struct TopicSummary {
  std::string type;                            // ROS type, or "rinex_obs"/"rinex_nav"/"ubx"
  std::size_t read = 0;                        // messages taken from the input
  std::size_t delivered = 0;                   // messages handed on in the stream
  std::map<std::string, std::size_t> dropped;  // whole messages left out, by reason
  std::map<std::string, std::size_t> removed;  // parts left out (points, signals), by reason
};

struct SourceSummary {
  std::string path;
  std::string format;  // "rosbag1", "rinex_obs", "rinex_nav", "ubx"
  std::map<std::string, TopicSummary> topics;
  // Problems that cost more than single messages (a topic of the wrong type, a corrupt chunk
  // that ended the reading), each naming the file.
  std::vector<std::string> errors;

  TopicSummary& topic(const std::string& name) { return topics[name]; }
  std::size_t total_read() const;
  std::size_t total_delivered() const;
  std::size_t total_dropped() const;
  // One line per topic: "TOPIC: read N, delivered N, dropped N (reason N, ...)".
  std::vector<std::string> describe() const;
};

}  // namespace livgo::ingest
