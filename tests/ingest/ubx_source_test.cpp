// u-blox logs through RTKLIB's UBX decoder: RXM-RAWX epochs built byte by byte here, with a
// corrupted message and noise in between.
#include "ingest/ubx_source.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "ingest/inspect.hpp"
#include "ingest/rinex_source.hpp"
#include "tests/ingest/ingest_test_util.hpp"

namespace livgo::ingest {
namespace {

using test::Bytes;
using test::put;
const auto frame = test::ubx_frame;

struct RawxMeasurement {
  std::uint8_t gnss_id, sv_id, sig_id;
  double pr_m, cp_cycles;
  float doppler_hz;
  std::uint8_t cno;
};

Bytes rawx(double tow, std::uint16_t week, const std::vector<RawxMeasurement>& meas) {
  Bytes p(16 + 32 * meas.size(), 0);
  put(p, 0, tow);
  put(p, 8, week);
  p[10] = 18;  // leap seconds
  p[11] = static_cast<std::uint8_t>(meas.size());
  p[12] = 0x01;  // leap seconds valid
  p[13] = 1;     // version
  for (std::size_t i = 0; i < meas.size(); ++i) {
    const std::size_t o = 16 + 32 * i;
    put(p, o + 0, meas[i].pr_m);
    put(p, o + 8, meas[i].cp_cycles);
    put(p, o + 16, meas[i].doppler_hz);
    p[o + 20] = meas[i].gnss_id;
    p[o + 21] = meas[i].sv_id;
    p[o + 22] = meas[i].sig_id;
    put(p, o + 24, std::uint16_t{5000});  // lock time, ms
    p[o + 26] = meas[i].cno;
    p[o + 27] = 3;     // prStdev
    p[o + 28] = 2;     // cpStdev
    p[o + 29] = 4;     // doStdev
    p[o + 30] = 0x07;  // trkStat: pr, cp valid, half cycle resolved
  }
  return frame(0x02, 0x15, p);
}

TEST(UbxSource, RawxEpochsDecodeAndBadMessagesAreCounted) {
  const auto path = (test::fresh_dir("ubx") / "log.ubx").string();
  const std::vector<RawxMeasurement> meas = {
      {0, 5, 0, 21234567.125, 111589123.5, -1234.5f, 45},  // GPS G05 L1C/A
      {2, 11, 0, 23456789.25, 123266666.25, 543.25f, 40},  // Galileo E11 E1C
  };
  Bytes log = {'$', 'G', 'N', 'G', 'G', 'A', ',', '\r', '\n'};  // NMEA text in between
  const Bytes first = rawx(122400.0, 2320, meas);
  log.insert(log.end(), first.begin(), first.end());
  Bytes broken = rawx(122401.0, 2320, meas);
  broken[20] ^= 0x5A;  // checksum no longer matches
  log.insert(log.end(), broken.begin(), broken.end());
  const Bytes second = rawx(122402.0, 2320, meas);
  log.insert(log.end(), second.begin(), second.end());
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(log.data()), static_cast<std::streamsize>(log.size()));

  EXPECT_EQ(detect_format(path), "ubx");
  UbxSource source(path);
  const auto messages = test::read_all(source);
  const auto epochs = test::all_of<GnssEpoch>(messages);
  ASSERT_EQ(epochs.size(), 2u);
  EXPECT_EQ(epochs[0].t, Time::from_week_tow(2320, 122400.0));
  EXPECT_EQ(epochs[1].t, Time::from_week_tow(2320, 122402.0));
  ASSERT_EQ(epochs[0].observations.size(), 2u);
  const GnssObservation& g = epochs[0].observations[0];
  EXPECT_EQ(g.sat, (SatelliteId{GnssSystem::gps, 5}));
  EXPECT_EQ(g.code_string(), "1C");
  EXPECT_EQ(g.frequency_hz, 1575.42e6);
  EXPECT_EQ(g.pseudorange_m, 21234567.125);
  EXPECT_EQ(g.carrier_phase_cycles, 111589123.5);
  EXPECT_EQ(g.doppler_hz, -1234.5);
  EXPECT_NEAR(g.cn0_dbhz, 45.0, 1e-3);
  const GnssObservation& e = epochs[0].observations[1];
  EXPECT_EQ(e.sat, (SatelliteId{GnssSystem::galileo, 11}));
  EXPECT_EQ(e.code_string(), "1C");
  EXPECT_EQ(e.pseudorange_m, 23456789.25);
  EXPECT_EQ(source.summary().format, "ubx");
  const TopicSummary& ts = source.summary().topics.at("log.ubx");
  EXPECT_EQ(ts.delivered, 2u);
  EXPECT_GE(ts.dropped.at("undecodable UBX message"), 1u);

  const SourceReport report = inspect_file(path, {});
  EXPECT_EQ(report.format, "ubx");
  EXPECT_EQ(report.gnss.epochs, 2u);
  EXPECT_EQ(report.gnss.satellites.at('G').size(), 1u);
  EXPECT_EQ(report.gnss.satellites.at('E').size(), 1u);
}

TEST(UbxSource, GarbageGivesNothingAndNoCrash) {
  const auto path = (test::fresh_dir("ubx_garbage") / "junk.ubx").string();
  Bytes junk = {0xB5, 0x62, 0x02, 0x15, 0xFF, 0xFF};  // a length beyond the file
  for (int i = 0; i < 3000; ++i) junk.push_back(static_cast<std::uint8_t>((i * 7919) & 0xFF));
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(junk.data()), static_cast<std::streamsize>(junk.size()));
  UbxSource source(path);
  const auto messages = test::read_all(source);
  EXPECT_TRUE(test::all_of<GnssEpoch>(messages).empty());
  EXPECT_THROW(UbxSource("/nonexistent/livgo.ubx"), InputError);
}

}  // namespace
}  // namespace livgo::ingest
