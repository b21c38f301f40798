#pragma once
// Several sources merged into one time-ordered stream. Each source is read ahead only as far as
// the reorder window (in time) and a message count cap, so memory stays bounded whatever the
// log size. Messages that arrive later than the window allows, and duplicates, are dropped
// and counted in that source's summary.
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "core/config.hpp"
#include "ingest/source.hpp"

namespace livgo::ingest {

struct MergedStreamOptions {
  // How far (s) a message may be out of order within its source and still be sorted in.
  // Bag record times lag header stamps by up to a scan period (0.1 s) plus transport delay.
  double reorder_window_s = 0.5;
  // Read-ahead cap per source, whatever the window (bounds memory on stamp jumps).
  int max_buffered_messages = 20000;
  void bind(ConfigSection& s);
};

class MergedStream {
 public:
  explicit MergedStream(const MergedStreamOptions& options = {});
  ~MergedStream();
  MergedStream(MergedStream&&) noexcept;
  MergedStream& operator=(MergedStream&&) noexcept;

  // Adds an input; returns its index, which SensorMessage::source carries.
  std::size_t add(std::unique_ptr<Source> source);
  // The earliest message over all inputs; nullopt when every input is exhausted. Messages come
  // in non-decreasing time; equal times keep the inputs' order (lower source index first).
  std::optional<SensorMessage> next();
  // Per input: its own counts plus what the stream dropped (reorder window, duplicates).
  std::vector<SourceSummary> summaries() const;

 private:
  struct Lane;
  MergedStreamOptions options_;
  std::vector<std::unique_ptr<Lane>> lanes_;
};

}  // namespace livgo::ingest
