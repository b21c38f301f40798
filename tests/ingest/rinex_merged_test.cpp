// RINEX sources on the shared real recordings, and the merged stream's ordering, reorder
// window, duplicate handling, bounded read-ahead and summaries.
#include <gtest/gtest.h>

#include <deque>
#include <set>

#include "ingest/merged_stream.hpp"
#include "ingest/rinex_source.hpp"
#include "tests/ingest/ingest_test_util.hpp"
#include "tests/test_data.hpp"

namespace livgo::ingest {
namespace {

using test::read_all;

std::map<char, std::set<int>> satellites(const std::vector<SensorMessage>& messages) {
  std::map<char, std::set<int>> out;
  for (const auto& m : messages) {
    for (const auto& o : std::get<GnssEpoch>(m.data).observations)
      out[system_letter(o.sat.system)].insert(o.sat.prn);
  }
  return out;
}

void expect_time_ordered(const std::vector<SensorMessage>& messages) {
  for (std::size_t i = 1; i < messages.size(); ++i)
    ASSERT_LE(messages[i - 1].t, messages[i].t) << i;
}

TEST(RinexSource, Geonet0759Rinex210GpsOnly) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/geonet_0759_static/07590920.05o");
  const std::string dir = livgo::test::shared_data("gnss/geonet_0759_static/");
  EXPECT_EQ(detect_format(dir + "07590920.05o"), "rinex_obs");
  EXPECT_EQ(detect_format(dir + "07590920.05n"), "rinex_nav");
  RinexObsSource obs(dir + "07590920.05o");
  const auto epochs = read_all(obs);
  ASSERT_EQ(epochs.size(), 120u);
  expect_time_ordered(epochs);
  const auto sats = satellites(epochs);
  ASSERT_EQ(sats.size(), 1u);
  EXPECT_EQ(sats.begin()->first, 'G');
  EXPECT_EQ(obs.summary().topics.begin()->second.delivered, 120u);
  EXPECT_EQ(obs.summary().total_dropped(), 0u);

  RinexNavSource nav({dir + "07590920.05n"});
  const auto ephs = read_all(nav);
  expect_time_ordered(ephs);
  std::size_t kepler = 0;
  for (const auto& m : ephs) {
    if (const auto* e = std::get_if<rtk::KeplerEphemeris>(&m.data)) {
      EXPECT_EQ(e->sat.system, GnssSystem::gps);
      ++kepler;
    }
  }
  EXPECT_EQ(kepler, nav.navigation().num_ephemerides());
  EXPECT_GT(kepler, 0u);
}

TEST(RinexSource, SeptentrioRinex304FiveSystems) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/septentrio_static/rover.obs");
  const std::string dir = livgo::test::shared_data("gnss/septentrio_static/");
  RinexNavSource nav({dir + "base.nav"});
  RinexObsSource obs(dir + "rover.obs", &nav.navigation());
  const auto epochs = read_all(obs);
  ASSERT_EQ(epochs.size(), 301u);
  expect_time_ordered(epochs);
  const auto sats = satellites(epochs);
  EXPECT_EQ(sats.size(), 5u);
  for (char s : {'G', 'R', 'E', 'C', 'J'}) EXPECT_TRUE(sats.count(s)) << s;
  // GLONASS frequencies come from the navigation file's channels.
  for (const auto& o : std::get<GnssEpoch>(epochs.front().data).observations)
    EXPECT_GT(o.frequency_hz, 1e9) << o.sat.to_string() << o.code_string();
}

// A source from a list, standing in for a bag.
class ListSource : public Source {
 public:
  explicit ListSource(std::vector<std::pair<std::int64_t, std::string>> items) {
    summary_.path = "list";
    summary_.format = "test";
    for (auto& [ms, topic] : items) {
      ImuSample imu;
      imu.t = Time::from_ns(ms * 1'000'000);
      items_.push_back(SensorMessage{imu.t, topic, 0, imu});
    }
  }
  std::optional<SensorMessage> next() override {
    if (items_.empty()) return std::nullopt;
    SensorMessage m = items_.front();
    items_.pop_front();
    ++summary_.topic(m.topic).read;
    ++summary_.topic(m.topic).delivered;
    return m;
  }
  const SourceSummary& summary() const override { return summary_; }

 private:
  std::deque<SensorMessage> items_;
  SourceSummary summary_;
};

TEST(MergedStream, MergesSourcesInTimeOrderWithReorderWindow) {
  MergedStreamOptions options;
  options.reorder_window_s = 0.05;
  MergedStream stream(options);
  // Source 0: slightly out of order (20 ms, inside the window), a duplicate, and one message
  // that comes 200 ms late (beyond the window).
  stream.add(
      std::make_unique<ListSource>(std::vector<std::pair<std::int64_t, std::string>>{{100, "/a"},
                                                                                     {120, "/a"},
                                                                                     {110, "/a"},
                                                                                     {110, "/a"},
                                                                                     {130, "/a"},
                                                                                     {200, "/a"},
                                                                                     {300, "/a"},
                                                                                     {400, "/a"},
                                                                                     {150, "/a"},
                                                                                     {500, "/a"}}));
  stream.add(std::make_unique<ListSource>(
      std::vector<std::pair<std::int64_t, std::string>>{{105, "/b"}, {110, "/b"}, {350, "/b"}}));
  std::vector<SensorMessage> out;
  while (auto m = stream.next()) out.push_back(*m);
  std::vector<std::int64_t> times;
  for (const auto& m : out) times.push_back(m.t.ns() / 1'000'000);
  EXPECT_EQ(times,
            (std::vector<std::int64_t>{100, 105, 110, 110, 120, 130, 200, 300, 350, 400, 500}));
  // At equal times the lower source index comes first.
  EXPECT_EQ(out[2].source, 0u);
  EXPECT_EQ(out[3].source, 1u);
  const auto summaries = stream.summaries();
  ASSERT_EQ(summaries.size(), 2u);
  const TopicSummary& a = summaries[0].topics.at("/a");
  EXPECT_EQ(a.read, 10u);
  EXPECT_EQ(a.delivered, 8u);
  EXPECT_EQ(a.dropped.at("duplicate"), 1u);
  EXPECT_EQ(a.dropped.at("older than the reorder window"), 1u);
  EXPECT_EQ(summaries[1].total_dropped(), 0u);
}

// Counts how far the consumer lets it be read ahead.
class EndlessImu : public Source {
 public:
  explicit EndlessImu(std::size_t count) : count_(count) {}
  std::optional<SensorMessage> next() override {
    if (produced_ >= count_) return std::nullopt;
    ImuSample imu;
    imu.t = Time::from_ns(static_cast<std::int64_t>(produced_) * 5'000'000);  // 200 Hz
    ++produced_;
    return SensorMessage{imu.t, "/imu", 0, imu};
  }
  const SourceSummary& summary() const override { return summary_; }
  std::size_t produced() const { return produced_; }

 private:
  std::size_t count_;
  std::size_t produced_ = 0;
  SourceSummary summary_;
};

TEST(MergedStream, ReadAheadStaysWithinTheWindow) {
  MergedStreamOptions options;
  options.reorder_window_s = 0.5;  // 100 samples at 200 Hz
  MergedStream stream(options);
  auto source = std::make_unique<EndlessImu>(200000);
  const EndlessImu* imu = source.get();
  stream.add(std::move(source));
  std::size_t consumed = 0;
  std::size_t max_ahead = 0;
  while (stream.next()) {
    ++consumed;
    max_ahead = std::max(max_ahead, imu->produced() - consumed);
  }
  EXPECT_EQ(consumed, 200000u);
  EXPECT_LE(max_ahead, 102u);

  // The count cap bounds read-ahead even when the window would allow more.
  options.reorder_window_s = 1e6;
  options.max_buffered_messages = 10;
  MergedStream capped(options);
  auto second = std::make_unique<EndlessImu>(1000);
  const EndlessImu* imu2 = second.get();
  capped.add(std::move(second));
  consumed = 0;
  max_ahead = 0;
  while (capped.next()) {
    ++consumed;
    max_ahead = std::max(max_ahead, imu2->produced() - consumed);
  }
  EXPECT_EQ(consumed, 1000u);
  EXPECT_LE(max_ahead, 10u);
}

TEST(MergedStream, RinexAndNavMergeIntoOneStream) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/geonet_0759_static/07590920.05o");
  const std::string dir = livgo::test::shared_data("gnss/geonet_0759_static/");
  MergedStream stream;
  stream.add(std::make_unique<RinexObsSource>(dir + "07590920.05o"));
  stream.add(std::make_unique<RinexNavSource>(std::vector<std::string>{dir + "07590920.05n"}));
  std::size_t epochs = 0, ephemerides = 0;
  Time last;
  bool first = true;
  while (auto m = stream.next()) {
    if (!first) {
      EXPECT_LE(last, m->t);
    }
    first = false;
    last = m->t;
    if (std::holds_alternative<GnssEpoch>(m->data)) {
      ++epochs;
      EXPECT_EQ(m->source, 0u);
    }
    if (std::holds_alternative<rtk::KeplerEphemeris>(m->data)) ++ephemerides;
  }
  EXPECT_EQ(epochs, 120u);
  EXPECT_GT(ephemerides, 0u);
  const auto s = stream.summaries();
  EXPECT_EQ(s[0].format, "rinex_obs");
  EXPECT_EQ(s[0].total_delivered(), 120u);
  EXPECT_EQ(s[1].format, "rinex_nav");
}

}  // namespace
}  // namespace livgo::ingest
