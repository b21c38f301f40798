#include "ingest/merged_stream.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <utility>

namespace livgo::ingest {

namespace {

// What makes two messages of one topic the same: their time, plus the satellite for
// ephemerides (a receiver may deliver several in one instant).
std::string identity(const SensorMessage& m) {
  std::string key = m.topic + '\n' + std::to_string(m.t.ns());
  if (const auto* e = std::get_if<rtk::KeplerEphemeris>(&m.data)) {
    key += e->sat.to_string() + std::to_string(e->toe.ns());
  } else if (const auto* g = std::get_if<rtk::GlonassEphemeris>(&m.data)) {
    key += g->sat.to_string() + std::to_string(g->toe.ns());
  }
  return key;
}

}  // namespace

void MergedStreamOptions::bind(ConfigSection& s) {
  s.field("reorder_window_s", reorder_window_s,
          "how far (s) a message may be out of order within its input and still be sorted in");
  s.field("max_buffered_messages", max_buffered_messages,
          "read-ahead cap per input (bounds memory when stamps jump)");
}

struct MergedStream::Lane {
  std::unique_ptr<Source> source;
  std::size_t index = 0;
  std::multimap<Time, SensorMessage> buffer;  // equal times keep arrival order
  bool exhausted = false;
  bool any_out = false;
  Time last_out;
  // Identities of the messages buffered or emitted at last_out (the duplicate check), and the
  // same by time so that older ones can be forgotten: a message older than last_out is
  // dropped before the check anyway.
  std::set<std::string> recent;
  std::multimap<Time, std::string> recent_by_time;
  std::map<std::string, std::map<std::string, std::size_t>> dropped;  // topic -> reason -> n

  void drop(const SensorMessage& m, const char* reason) { ++dropped[m.topic][reason]; }

  void accept(SensorMessage m) {
    m.source = index;
    if (any_out && m.t < last_out) {
      drop(m, "older than the reorder window");
      return;
    }
    const std::string id = identity(m);
    if (recent.count(id)) {
      drop(m, "duplicate");
      return;
    }
    recent.insert(id);
    recent_by_time.emplace(m.t, id);
    const Time t = m.t;
    buffer.emplace(t, std::move(m));
  }

  void fill(const MergedStreamOptions& o) {
    const std::int64_t window_ns = static_cast<std::int64_t>(o.reorder_window_s * 1e9);
    while (
        !exhausted && static_cast<int>(buffer.size()) < std::max(1, o.max_buffered_messages) &&
        (buffer.empty() || diff_ns(buffer.rbegin()->first, buffer.begin()->first) <= window_ns)) {
      std::optional<SensorMessage> m = source->next();
      if (!m) {
        exhausted = true;
        break;
      }
      accept(std::move(*m));
    }
  }

  SensorMessage pop() {
    auto first = buffer.begin();
    SensorMessage m = std::move(first->second);
    buffer.erase(first);
    const auto stale_end = recent_by_time.lower_bound(m.t);
    for (auto it = recent_by_time.begin(); it != stale_end; ++it) recent.erase(it->second);
    recent_by_time.erase(recent_by_time.begin(), stale_end);
    any_out = true;
    last_out = m.t;
    return m;
  }
};

MergedStream::MergedStream(const MergedStreamOptions& options) : options_(options) {}
MergedStream::~MergedStream() = default;
MergedStream::MergedStream(MergedStream&&) noexcept = default;
MergedStream& MergedStream::operator=(MergedStream&&) noexcept = default;

std::size_t MergedStream::add(std::unique_ptr<Source> source) {
  auto lane = std::make_unique<Lane>();
  lane->source = std::move(source);
  lane->index = lanes_.size();
  lanes_.push_back(std::move(lane));
  return lanes_.size() - 1;
}

std::optional<SensorMessage> MergedStream::next() {
  Lane* best = nullptr;
  for (auto& lane : lanes_) {
    lane->fill(options_);
    if (lane->buffer.empty()) continue;
    if (!best || lane->buffer.begin()->first < best->buffer.begin()->first) best = lane.get();
  }
  if (!best) return std::nullopt;
  return best->pop();
}

std::vector<SourceSummary> MergedStream::summaries() const {
  std::vector<SourceSummary> out;
  for (const auto& lane : lanes_) {
    SourceSummary s = lane->source->summary();
    for (const auto& [topic, reasons] : lane->dropped) {
      TopicSummary& t = s.topic(topic);
      for (const auto& [reason, n] : reasons) {
        t.dropped[reason] += n;
        t.delivered -= std::min(t.delivered, n);
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace livgo::ingest
