#pragma once
// A raw u-blox log (UBX RXM-RAWX + RXM-SFRBX; other messages, NMEA text in between, are
// skipped) as a Source, through RTKLIB's UBX decoder. Topic: the file name. Observations stay
// in GPS time; ephemerides and ionosphere parameters are keyed by the last epoch before them
// (when the receiver delivered them), their own transmission time before the first epoch.
#include <memory>
#include <optional>
#include <string>

#include "ingest/source.hpp"

namespace livgo::rtk {
class UbxDecoder;
}

namespace livgo::ingest {

class UbxSource : public Source {
 public:
  // Throws InputError naming the file when it cannot be opened.
  explicit UbxSource(const std::string& path);
  ~UbxSource() override;

  std::optional<SensorMessage> next() override;
  const SourceSummary& summary() const override;

 private:
  void update_error_count();
  std::string topic_;
  std::unique_ptr<rtk::UbxDecoder> decoder_;
  SourceSummary summary_;
  Time last_time_;
};

}  // namespace livgo::ingest
