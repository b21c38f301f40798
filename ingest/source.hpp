#pragma once
// The interface every input implements: a pull stream of SensorMessages in (nearly) time
// order, read incrementally, with a running summary.
#include <optional>

#include "ingest/sensor_message.hpp"
#include "ingest/source_summary.hpp"

namespace livgo::ingest {

class Source {
 public:
  virtual ~Source() = default;
  // The next message, nullopt at the end. Bad messages are counted in summary() and skipped;
  // only a problem that makes the input unusable from the start throws (InputError).
  virtual std::optional<SensorMessage> next() = 0;
  virtual const SourceSummary& summary() const = 0;
};

}  // namespace livgo::ingest
