#include "ingest/ubx_source.hpp"

#include <filesystem>

#include "core/rtklib/ubx_decoder.hpp"

namespace livgo::ingest {

UbxSource::UbxSource(const std::string& path)
    : topic_(std::filesystem::path(path).filename().string()),
      decoder_(std::make_unique<rtk::UbxDecoder>(path)) {
  summary_.path = path;
  summary_.format = "ubx";
  summary_.topic(topic_).type = "ubx";
}

UbxSource::~UbxSource() = default;

void UbxSource::update_error_count() {
  TopicSummary& ts = summary_.topic(topic_);
  if (decoder_->errors() > 0) ts.dropped["undecodable UBX message"] = decoder_->errors();
}

std::optional<SensorMessage> UbxSource::next() {
  std::optional<rtk::UbxItem> item = decoder_->next();
  update_error_count();
  if (!item) return std::nullopt;
  TopicSummary& ts = summary_.topic(topic_);
  ++ts.read;
  ++ts.delivered;
  switch (item->kind) {
    case rtk::UbxItem::Kind::epoch:
      last_time_ = item->epoch.t;
      return SensorMessage{item->epoch.t, topic_, 0, std::move(item->epoch)};
    case rtk::UbxItem::Kind::ephemeris: {
      // A receiver decodes an ephemeris when it has heard it: no later than the last epoch.
      const Time t = last_time_.ns() != 0 ? last_time_ : item->ephemeris.ttr;
      return SensorMessage{t, topic_, 0, item->ephemeris};
    }
    case rtk::UbxItem::Kind::glonass_ephemeris: {
      const Time t = last_time_.ns() != 0 ? last_time_ : item->glonass_ephemeris.tof;
      return SensorMessage{t, topic_, 0, item->glonass_ephemeris};
    }
    case rtk::UbxItem::Kind::iono:
      return SensorMessage{last_time_, topic_, 0, IonoParameters{last_time_, item->iono}};
  }
  return std::nullopt;
}

const SourceSummary& UbxSource::summary() const { return summary_; }

}  // namespace livgo::ingest
