// u-blox RXM-SFRBX through RTKLIB's UBX decoder: a GPS LNAV ephemeris and the subframe 4
// page 18 ionosphere parameters encoded here into subframes per IS-GPS-200 (scale factors,
// two's complement, semicircles, parity), delivered as u-blox does, and decoded back.
//
// What RTKLIB 2.4.3 b34 does with them (src/rcv/ublox.c, src/rcvraw.c), relied on below:
// - decode_rxmsfrbx -> decode_nav: needs a payload of >= 48 bytes (8 + 10 words, else -1),
//   keeps bits 29..6 of each little-endian U4 word (`U4(p)>>6`, the 24 data bits: u-blox puts a
//   30-bit word in bits 29..0 and has already undone the D30* inversion), ignores the parity,
//   does not check the LNAV preamble (only `U4>>24 == 0x8B` to skip CNAV, which an LNAV word
//   in bits 29..0 never matches), reads the subframe ID at bit 43 (HOW) and returns -1 for an
//   ID outside 1..5. numWords, version and the TOW sequence are not checked.
// - Subframe 3 triggers decode_eph -> decode_frame (decode_frame_eph): subframe IDs 1/2/3 and
//   IODE(sf2) == IODE(sf3) == IODC & 0xff must hold. The 10-bit week is resolved by
//   adjgpsweek() from the computer clock (not from RXM-RAWX), right for week 2320 until 2034.
//   Unless -EPHALL, an ephemeris with the same IODE, IODC, toe and toc as the last one of the
//   satellite is dropped (return 0), so the next frame repeating it gives nothing new.
// - Subframe 4/5 triggers decode_ionutc: page 18 (SV ID 56) gives Klobuchar alpha/beta and
//   UTC parameters, status 9, which UbxDecoder turns into an iono item.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <vector>

#include "ingest/ubx_source.hpp"
#include "tests/ingest/ingest_test_util.hpp"

namespace livgo::ingest {
namespace {

using test::Bytes;
using test::put;
const auto frame = test::ubx_frame;

// One RXM-RAWX epoch with G05 L1C/A, as in ubx_source_test.cpp: gives the receiver time.
Bytes rawx(double tow, std::uint16_t week) {
  Bytes p(16 + 32, 0);
  put(p, 0, tow);
  put(p, 8, week);
  p[10] = 18;  // leap seconds
  p[11] = 1;   // numMeas
  p[12] = 0x01;
  p[13] = 1;  // version
  put(p, 16 + 0, 21234567.125);
  put(p, 16 + 8, 111589123.5);
  put(p, 16 + 16, -1234.5f);
  p[16 + 20] = 0;  // GPS
  p[16 + 21] = 5;  // G05
  p[16 + 22] = 0;  // L1C/A
  put(p, 16 + 24, std::uint16_t{5000});
  p[16 + 26] = 45;
  p[16 + 28] = 2;
  p[16 + 30] = 0x07;
  return frame(0x02, 0x15, p);
}

// ---- GPS LNAV encoder (IS-GPS-200 20.3) ---------------------------------------------------

constexpr double kSc2Rad = 3.1415926535898;  // RTKLIB's SC2RAD, the IS-GPS-200 pi

// A field of `value` with an LSB of 2^lsb_exp, rounded to the nearest LSB.
std::int64_t quantise(double value, int lsb_exp) {
  return std::llround(std::ldexp(value, -lsb_exp));
}

// Fills the 24 data bits d1..d24 of the 10 words of a subframe, MSB first (d1 = bit 23).
class SubframeBits {
 public:
  void u(std::int64_t value, int n) {
    if (value < 0 || value >= (std::int64_t{1} << n)) throw std::logic_error("field overflow");
    append(value, n);
  }
  void s(std::int64_t value, int n) {  // two's complement
    const std::int64_t half = std::int64_t{1} << (n - 1);
    if (value < -half || value >= half) throw std::logic_error("field overflow");
    append(value, n);
  }
  void zeros(int n) {
    for (; n > 0; n -= 32) append(0, n < 32 ? n : 32);
  }
  const std::array<std::uint32_t, 10>& words() const {
    if (pos_ != 240) throw std::logic_error("a subframe has 240 data bits");
    return words_;
  }

 private:
  void append(std::int64_t value, int n) {
    const auto bits = static_cast<std::uint64_t>(value);
    for (int i = n - 1; i >= 0; --i, ++pos_) {
      if (pos_ >= 240) throw std::logic_error("subframe overflow");
      const std::uint32_t bit = static_cast<std::uint32_t>((bits >> i) & 1u);
      words_[pos_ / 24] |= bit << (23 - pos_ % 24);
    }
  }
  std::array<std::uint32_t, 10> words_{};
  int pos_ = 0;
};

// TLM (preamble 0x8B) and HOW (TOW count of the next subframe start, subframe ID); the last
// two HOW bits are left 0 here and solved for parity by lnav_words.
void tlm_how(SubframeBits& b, int tow_count, int subframe_id) {
  b.u(0x8B, 8);
  b.u(0, 14);  // TLM message
  b.u(0, 1);   // integrity status flag
  b.u(0, 1);   // reserved
  b.u(tow_count, 17);
  b.u(0, 1);  // alert flag
  b.u(1, 1);  // anti-spoof on
  b.u(subframe_id, 3);
  b.u(0, 2);  // parity non-information bits
}

// Parity bits D25..D30 (IS-GPS-200 Table 20-XIV): the data bits d1..d24 in each sum, and whether
// D29* (true) or D30* (false) of the previous word enters it.
struct ParityEquation {
  bool with_d29_star;
  std::vector<int> bits;
};
const std::array<ParityEquation, 6> kParity = {{
    {true, {1, 2, 3, 5, 6, 10, 11, 12, 13, 14, 17, 18, 20, 23}},
    {false, {2, 3, 4, 6, 7, 11, 12, 13, 14, 15, 18, 19, 21, 24}},
    {true, {1, 3, 4, 5, 7, 8, 12, 13, 14, 15, 16, 19, 20, 22}},
    {false, {2, 4, 5, 6, 8, 9, 13, 14, 15, 16, 17, 20, 21, 23}},
    {false, {1, 3, 5, 6, 7, 9, 10, 14, 15, 16, 17, 18, 21, 22, 24}},
    {true, {3, 5, 6, 8, 9, 10, 11, 13, 15, 19, 22, 23, 24}},
}};

std::uint32_t parity(std::uint32_t data, std::uint32_t d29_star, std::uint32_t d30_star) {
  std::uint32_t out = 0;
  for (const ParityEquation& eq : kParity) {
    std::uint32_t p = eq.with_d29_star ? d29_star : d30_star;
    for (int d : eq.bits) p ^= (data >> (24 - d)) & 1u;
    out = (out << 1) | p;
  }
  return out;
}

// The 10 dwrd of an RXM-SFRBX: each 30-bit word in bits 29..0. On air the data bits are sent
// inverted when D30* is 1; the receiver undoes that (u-blox: "the receiver carries this out
// before the message output") and keeps the parity bits as received.
std::array<std::uint32_t, 10> lnav_words(const SubframeBits& bits) {
  std::array<std::uint32_t, 10> out{};
  std::uint32_t d29_star = 0, d30_star = 0;  // word 10 before ends in 00 (solved below)
  for (int w = 0; w < 10; ++w) {
    std::uint32_t data = bits.words()[w];
    std::uint32_t p = parity(data, d29_star, d30_star);
    if (w == 1 || w == 9) {
      // Words 2 and 10: bits 23/24 chosen so that D29 = D30 = 0, so the next word (and the
      // next subframe's TLM) starts uninverted, as IS-GPS-200 20.3.5.2 prescribes.
      for (std::uint32_t t = 0; t < 4 && (p & 3u) != 0; ++t) {
        data = (bits.words()[w] & ~3u) | t;
        p = parity(data, d29_star, d30_star);
      }
      if ((p & 3u) != 0) throw std::logic_error("no t bits zero D29/D30");
    }
    const std::uint32_t on_air = ((d30_star ? data ^ 0xFFFFFFu : data) << 6) | p;
    out[w] = d30_star ? on_air ^ 0x3FFFFFC0u : on_air;  // the receiver's polarity correction
    d29_star = (p >> 1) & 1u;
    d30_star = p & 1u;
  }
  return out;
}

// Subframe 1: week, L2 codes, URA, health, IODC, TGD, clock.
SubframeBits subframe1(const rtk::KeplerEphemeris& e, int tow_count) {
  SubframeBits b;
  tlm_how(b, tow_count, 1);
  b.u(e.week % 1024, 10);
  b.u(e.code, 2);
  b.u(e.ura, 4);
  b.u(e.health, 6);
  b.u(e.iodc >> 8, 2);
  b.u(0, 1);   // L2 P data flag
  b.zeros(87);  // reserved (rest of word 4, words 5-6, first 16 bits of word 7)
  b.s(quantise(e.tgd0, -31), 8);
  b.u(e.iodc & 0xFF, 8);
  b.u(quantise(e.toc.to_week_tow().tow, 4), 16);
  b.s(quantise(e.af2, -55), 8);
  b.s(quantise(e.af1, -43), 16);
  b.s(quantise(e.af0, -31), 22);
  b.u(0, 2);
  return b;
}

// Subframe 2: IODE, Crs, delta n, M0, Cuc, e, Cus, sqrt(A), toe, fit flag.
SubframeBits subframe2(const rtk::KeplerEphemeris& e, int tow_count) {
  SubframeBits b;
  tlm_how(b, tow_count, 2);
  b.u(e.iode, 8);
  b.s(quantise(e.crs, -5), 16);
  b.s(quantise(e.delta_n / kSc2Rad, -43), 16);
  b.s(quantise(e.M0 / kSc2Rad, -31), 32);
  b.s(quantise(e.cuc, -29), 16);
  b.u(quantise(e.e, -33), 32);
  b.s(quantise(e.cus, -29), 16);
  b.u(quantise(std::sqrt(e.A), -19), 32);
  b.u(quantise(e.toe_tow, 4), 16);
  b.u(e.fit_hours > 4.0 ? 1 : 0, 1);
  b.u(0, 5);  // AODO
  b.u(0, 2);
  return b;
}

// Subframe 3: Cic, OMEGA0, Cis, i0, Crc, omega, OMEGADOT, IODE, IDOT.
SubframeBits subframe3(const rtk::KeplerEphemeris& e, int tow_count) {
  SubframeBits b;
  tlm_how(b, tow_count, 3);
  b.s(quantise(e.cic, -29), 16);
  b.s(quantise(e.OMG0 / kSc2Rad, -31), 32);
  b.s(quantise(e.cis, -29), 16);
  b.s(quantise(e.i0 / kSc2Rad, -31), 32);
  b.s(quantise(e.crc, -5), 16);
  b.s(quantise(e.omg / kSc2Rad, -31), 32);
  b.s(quantise(e.OMG_dot / kSc2Rad, -43), 24);
  b.u(e.iode, 8);
  b.s(quantise(e.i_dot / kSc2Rad, -43), 14);
  b.u(0, 2);
  return b;
}

// Subframe 4 page 18 (SV ID 56): Klobuchar alpha/beta (s/semicircle^n, kept as such by
// RTKLIB) and UTC parameters.
SubframeBits subframe4_page18(const rtk::KlobucharParameters& k, int tow_count) {
  SubframeBits b;
  tlm_how(b, tow_count, 4);
  b.u(1, 2);  // data ID
  b.u(56, 6);
  b.s(quantise(k.alpha[0], -30), 8);
  b.s(quantise(k.alpha[1], -27), 8);
  b.s(quantise(k.alpha[2], -24), 8);
  b.s(quantise(k.alpha[3], -24), 8);
  b.s(quantise(k.beta[0], 11), 8);
  b.s(quantise(k.beta[1], 14), 8);
  b.s(quantise(k.beta[2], 16), 8);
  b.s(quantise(k.beta[3], 16), 8);
  b.s(quantise(-8.9e-15, -50), 24);  // A1
  b.s(quantise(-9.3e-10, -30), 32);  // A0
  b.u(405504 >> 12, 8);              // tot
  b.u(2320 % 256, 8);                // WNt
  b.s(18, 8);                        // delta t_LS
  b.u(2185 % 256, 8);                // WN_LSF
  b.u(7, 8);                         // DN
  b.s(18, 8);                        // delta t_LSF
  b.u(0, 14);                        // reserved
  b.u(0, 2);
  return b;
}

// A subframe whose HOW carries the invalid ID 7.
SubframeBits subframe_with_id7(int tow_count) {
  SubframeBits b;
  tlm_how(b, tow_count, 7);
  b.zeros(192);
  return b;
}

// RXM-SFRBX of a GPS subframe from satellite `prn`.
Bytes sfrbx(int prn, const SubframeBits& bits) {
  Bytes p(8 + 4 * 10, 0);
  p[0] = 0;  // gnssId GPS
  p[1] = static_cast<std::uint8_t>(prn);
  p[2] = 0;   // sigId (reserved before protocol 27): L1C/A
  p[3] = 0;   // freqId
  p[4] = 10;  // numWords
  p[5] = 3;   // chn
  p[6] = 2;   // version
  const auto words = lnav_words(bits);
  for (int i = 0; i < 10; ++i) put(p, 8 + 4 * static_cast<std::size_t>(i), words[i]);
  return frame(0x02, 0x13, p);
}

rtk::KeplerEphemeris sample_ephemeris() {
  rtk::KeplerEphemeris e;
  e.sat = {GnssSystem::gps, 5};
  e.week = 2320;
  e.toe_tow = 288000.0;
  e.toe = e.toc = Time::from_week_tow(2320, 288000.0);
  e.iodc = 0x15A;  // both IODC MSBs in use
  e.iode = e.iodc & 0xFF;
  e.health = 0;
  e.ura = 2;
  e.code = 1;  // P code on L2
  e.A = 26560123.4;
  e.e = 0.0100234;
  e.i0 = 0.9612345;
  e.omg = -1.4123456;
  e.OMG0 = -2.1098765;
  e.M0 = 1.2345678;
  e.delta_n = 4.81e-9;
  e.OMG_dot = -8.123e-9;
  e.i_dot = 2.512e-10;
  e.cuc = -1.8123e-6;
  e.cus = 8.5123e-6;
  e.crc = 245.31;
  e.crs = -35.69;
  e.cic = 1.1e-7;
  e.cis = -5.2e-8;
  e.af0 = -2.7012e-4;
  e.af1 = -1.2e-11;
  e.af2 = 0.0;
  e.tgd0 = -1.1e-8;
  e.tgd1 = 0.0;  // LNAV has no second group delay
  e.fit_hours = 4.0;
  return e;
}

void append(Bytes& log, const Bytes& more) { log.insert(log.end(), more.begin(), more.end()); }

// |decoded - sent| within half an LSB of 2^lsb_exp (times `unit`, SC2RAD for angles), plus a
// few ulps for the double arithmetic on both sides.
void expect_quantised(double decoded, double sent, int lsb_exp, double unit, const char* what) {
  const double slack = 8.0 * std::numeric_limits<double>::epsilon() * std::abs(sent);
  EXPECT_NEAR(decoded, sent, 0.5 * std::ldexp(1.0, lsb_exp) * unit + slack) << what;
}

TEST(UbxSfrbx, GpsLnavSubframesDecodeToTheEphemerisAndIono) {
  const auto path = (test::fresh_dir("ubx_sfrbx") / "nav.ubx").string();
  const rtk::KeplerEphemeris sent = sample_ephemeris();
  rtk::KlobucharParameters klobuchar;
  const double alpha[4] = {1.2e-8, 7.4506e-9, -5.9605e-8, -1.1921e-7};
  const double beta[4] = {90112.0, 16384.0, -196608.0, -65536.0};
  for (int i = 0; i < 4; ++i) {
    klobuchar.alpha[i] = alpha[i];
    klobuchar.beta[i] = beta[i];
  }
  // Frame starts at TOW 280800 s (2 h before toe); a HOW counts the next subframe's start.
  const int tow_count = 280800 / 6 + 1;

  Bytes log = {'$', 'G', 'P', 'T', 'X', 'T', ',', '\r', '\n'};  // text in between
  append(log, rawx(280799.0, 2320));
  append(log, sfrbx(5, subframe1(sent, tow_count)));
  Bytes broken = sfrbx(5, subframe2(sent, tow_count + 1));
  broken[6 + 8 + 4 * 4] ^= 0x5A;  // in a data word: checksum no longer matches
  append(log, broken);
  log.insert(log.end(), {0x00, 0xFF, 0x13, 0x37, 0xB5});  // noise
  append(log, sfrbx(5, subframe2(sent, tow_count + 1)));
  append(log, sfrbx(5, subframe3(sent, tow_count + 2)));
  append(log, sfrbx(5, subframe4_page18(klobuchar, tow_count + 3)));
  append(log, sfrbx(5, subframe_with_id7(tow_count + 4)));
  // The next frame repeats the same ephemeris (same IODE/IODC/toe/toc): nothing new.
  append(log, sfrbx(5, subframe1(sent, tow_count + 5)));
  append(log, sfrbx(5, subframe2(sent, tow_count + 6)));
  append(log, sfrbx(5, subframe3(sent, tow_count + 7)));
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(log.data()), static_cast<std::streamsize>(log.size()));

  UbxSource source(path);
  const auto messages = test::read_all(source);
  ASSERT_EQ(test::all_of<GnssEpoch>(messages).size(), 1u);
  const auto ephemerides = test::all_of<rtk::KeplerEphemeris>(messages);
  ASSERT_EQ(ephemerides.size(), 1u);
  const Time epoch = Time::from_week_tow(2320, 280799.0);
  for (const SensorMessage& m : messages) {
    EXPECT_EQ(m.t, epoch);  // ephemeris and iono keyed by the last epoch before them
  }

  const rtk::KeplerEphemeris& got = ephemerides[0];
  EXPECT_EQ(got.sat, sent.sat);
  EXPECT_EQ(got.week, 2320);
  EXPECT_EQ(got.toe_tow, 288000.0);
  EXPECT_EQ(got.toe, sent.toe);
  EXPECT_EQ(got.toc, sent.toc);
  EXPECT_EQ(got.ttr, Time::from_week_tow(2320, 6.0 * tow_count));  // from subframe 1's HOW
  EXPECT_EQ(got.iode, sent.iode);
  EXPECT_EQ(got.iodc, sent.iodc);
  EXPECT_EQ(got.health, sent.health);
  EXPECT_EQ(got.ura, sent.ura);
  EXPECT_EQ(got.code, sent.code);
  EXPECT_EQ(got.fit_hours, 4.0);
  // A = sqrt(A)^2: half an LSB of sqrt(A) becomes 2 sqrt(A) times that.
  expect_quantised(got.A, sent.A, -19, 2.0 * std::sqrt(sent.A) * (1.0 + 1e-6), "A");
  expect_quantised(got.e, sent.e, -33, 1.0, "e");
  expect_quantised(got.i0, sent.i0, -31, kSc2Rad, "i0");
  expect_quantised(got.omg, sent.omg, -31, kSc2Rad, "omg");
  expect_quantised(got.OMG0, sent.OMG0, -31, kSc2Rad, "OMG0");
  expect_quantised(got.M0, sent.M0, -31, kSc2Rad, "M0");
  expect_quantised(got.delta_n, sent.delta_n, -43, kSc2Rad, "delta_n");
  expect_quantised(got.OMG_dot, sent.OMG_dot, -43, kSc2Rad, "OMG_dot");
  expect_quantised(got.i_dot, sent.i_dot, -43, kSc2Rad, "i_dot");
  expect_quantised(got.cuc, sent.cuc, -29, 1.0, "cuc");
  expect_quantised(got.cus, sent.cus, -29, 1.0, "cus");
  expect_quantised(got.cic, sent.cic, -29, 1.0, "cic");
  expect_quantised(got.cis, sent.cis, -29, 1.0, "cis");
  expect_quantised(got.crc, sent.crc, -5, 1.0, "crc");
  expect_quantised(got.crs, sent.crs, -5, 1.0, "crs");
  expect_quantised(got.af0, sent.af0, -31, 1.0, "af0");
  expect_quantised(got.af1, sent.af1, -43, 1.0, "af1");
  expect_quantised(got.af2, sent.af2, -55, 1.0, "af2");
  expect_quantised(got.tgd0, sent.tgd0, -31, 1.0, "tgd0");
  EXPECT_EQ(got.tgd1, 0.0);

  const auto iono = test::all_of<IonoParameters>(messages);
  ASSERT_EQ(iono.size(), 1u);
  EXPECT_EQ(iono[0].t, epoch);
  const int alpha_exp[4] = {-30, -27, -24, -24};
  const int beta_exp[4] = {11, 14, 16, 16};
  for (int i = 0; i < 4; ++i) {
    expect_quantised(iono[0].klobuchar.alpha[i], alpha[i], alpha_exp[i], 1.0, "alpha");
    expect_quantised(iono[0].klobuchar.beta[i], beta[i], beta_exp[i], 1.0, "beta");
  }

  // The broken checksum and the subframe ID 7 (decode_nav returns -1 for it).
  const TopicSummary& ts = source.summary().topics.at("nav.ubx");
  EXPECT_EQ(ts.dropped.at("undecodable UBX message"), 2u);
  EXPECT_EQ(ts.delivered, 3u);  // epoch, ephemeris, iono
}

}  // namespace
}  // namespace livgo::ingest
