#pragma once
// RINEX 2.10-3.04 observation and navigation files through the RTKLIB adapter, as Sources.
// RTKLIB reads a file in one go, so these hold one file's content (RINEX files are small next
// to bags: a day at 1 Hz is tens of MB) and hand it out message by message.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/rtklib/rtklib_adapter.hpp"
#include "ingest/source.hpp"

namespace livgo::ingest {

// Epochs in time order (topic: the file name). Epochs with the same time as the previous one
// are dropped as duplicates; RINEX 3 epoch lines ('>') that do not parse are counted
// ("malformed epoch line", the first one's line number in the summary errors).
class RinexObsSource : public Source {
 public:
  // `nav` (optional) gives GLONASS channels, hence carrier frequencies. Throws InputError
  // naming the file when it is not a RINEX observation file or holds no epochs.
  explicit RinexObsSource(const std::string& path, const rtk::Navigation* nav = nullptr);

  std::optional<SensorMessage> next() override;
  const SourceSummary& summary() const override { return summary_; }
  const rtk::StationInfo& station() const { return station_; }

 private:
  std::string topic_;
  rtk::StationInfo station_;
  std::vector<GnssEpoch> epochs_;
  std::size_t next_ = 0;
  SourceSummary summary_;
};

// Ephemerides of one or more navigation files, each at its transmission time (GLONASS: frame
// time; the toe when the file gives none), and the ionosphere parameters at the earliest of
// them. Topic: the first file name.
class RinexNavSource : public Source {
 public:
  // Throws InputError naming the file when one is missing or gives no ephemeris.
  explicit RinexNavSource(const std::vector<std::string>& paths);

  std::optional<SensorMessage> next() override;
  const SourceSummary& summary() const override { return summary_; }
  const rtk::Navigation& navigation() const { return navigation_; }

 private:
  rtk::Navigation navigation_;
  std::vector<SensorMessage> messages_;
  std::size_t next_ = 0;
  SourceSummary summary_;
};

// "rosbag1", "rinex_obs", "rinex_nav", "ubx", or "" when the content is none of them.
std::string detect_format(const std::string& path);

}  // namespace livgo::ingest
