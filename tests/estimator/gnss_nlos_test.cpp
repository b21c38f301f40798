// NLOS in the simulated `urban` street canyon (ctest fixture simulate.urban_gnss_log: 120 s,
// GNSS only), scored per satellite against the simulator's truth_gnss_nlos.csv: which
// pseudoranges reached the GNSS-only filter only by a reflection, and what the integrity steps
// (masks, RAIM, gate, robust step) did with them; the filter's error meanwhile stays bounded.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "core/geodesy/enu_frame.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "estimator/gnss/gnss_filter.hpp"
#include "eval/tum_io.hpp"

namespace livgo::gnss {
namespace {

const std::string kLog = LIVGO_URBAN_GNSS_LOG;

// (epoch time in ms, satellite) -> extra path of the reflection, m.
std::map<std::pair<std::int64_t, std::string>, double> read_nlos_truth(const std::string& path) {
  std::map<std::pair<std::int64_t, std::string>, double> out;
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string t, sat, extra;
    if (!std::getline(fields, t, ',') || !std::getline(fields, sat, ',') ||
        !std::getline(fields, extra)) {
      ADD_FAILURE() << path << ": " << line;
      continue;
    }
    out[{std::llround(std::stod(t) * 1000.0), sat}] = std::stod(extra);
  }
  return out;
}

struct Tally {
  int total = 0;
  std::map<std::string, int> by_outcome;
  int rejected() const {
    int n = 0;
    for (const char* r : {"masked", "raim", "gate", "robust"}) {
      const auto f = by_outcome.find(r);
      if (f != by_outcome.end()) n += f->second;
    }
    return n;
  }
  int deweighted() const {
    const auto f = by_outcome.find("deweighted");
    return f == by_outcome.end() ? 0 : f->second;
  }
};

struct NlosScore {
  Tally bins[3];  // by extra path: 5-20 m, 20-50 m, >= 50 m
  Tally line_of_sight;
  double rms_error_m = 0.0, max_error_m = 0.0;
  int solutions = 0, epochs = 0;
};

const char* const kBinNames[] = {"5-20 m", "20-50 m", ">= 50 m"};

NlosScore score(const SppOptions& spp, const char* label) {
  NlosScore out;
  const rtk::Navigation nav = rtk::read_rinex_nav({kLog + "/gnss.nav"});
  const rtk::ObservationFile obs = rtk::read_rinex_obs(kLog + "/gnss.obs", &nav);
  const auto truth = read_nlos_truth(kLog + "/truth_gnss_nlos.csv");
  EXPECT_GT(truth.size(), 100u) << "the urban scenario should have NLOS";
  const eval::Trajectory gt = eval::read_tum(kLog + "/groundtruth.tum");
  EXPECT_TRUE(gt.enu_origin);
  if (!gt.enu_origin) return out;
  const geo::EnuFrame enu(*gt.enu_origin);
  GnssFilter filter(nav, spp, GnssFilterOptions{});
  const double edges[] = {5.0, 20.0, 50.0, 1e9};
  double sum_error2 = 0.0;
  std::size_t gt_index = 0;
  for (const GnssEpoch& epoch : obs.epochs) {
    const FilterEpoch e = filter.process(epoch);
    ++out.epochs;
    const std::int64_t ms = std::llround(epoch.t.seconds() * 1000.0);
    for (const SatelliteOutcome& s : e.satellites) {
      const Outcome o = s.of(MeasurementType::pseudorange);
      if (o == Outcome::none || o == Outcome::unavailable) continue;
      const auto found = truth.find({ms, s.sat.to_string()});
      Tally* tally = &out.line_of_sight;
      for (int b = 0; found != truth.end() && b < 3; ++b) {
        if (found->second >= edges[b] && found->second < edges[b + 1]) tally = &out.bins[b];
      }
      ++tally->total;
      ++tally->by_outcome[to_string(o)];
    }
    if (!e.valid()) continue;
    // Antenna against the IMU truth: the lever arm (0.67 m in urban) is inside the bounds.
    while (gt_index + 1 < gt.poses.size() && gt.poses[gt_index + 1].time <= epoch.t) ++gt_index;
    const double error = (enu.from_ecef(e.position_ecef) - gt.poses[gt_index].position).norm();
    out.max_error_m = std::max(out.max_error_m, error);
    sum_error2 += error * error;
    ++out.solutions;
  }
  out.rms_error_m = std::sqrt(sum_error2 / std::max(1, out.solutions));
  for (int b = 0; b < 3; ++b) {
    std::string reasons;
    for (const auto& [reason, n] : out.bins[b].by_outcome)
      reasons += " " + reason + " " + std::to_string(n);
    const double total = std::max(1, out.bins[b].total);
    std::printf("%s: NLOS %-8s %5d pseudoranges: %5.1f %% rejected, %5.1f %% deweighted (%s )\n",
                label, kBinNames[b], out.bins[b].total, 100.0 * out.bins[b].rejected() / total,
                100.0 * out.bins[b].deweighted() / total, reasons.c_str());
  }
  std::printf("%s: line of sight %5d pseudoranges: %5.1f %% rejected\n", label,
              out.line_of_sight.total,
              100.0 * out.line_of_sight.rejected() / std::max(1, out.line_of_sight.total));
  std::printf("%s: filter error against the truth: RMS %.2f m, max %.2f m over %d of %d epochs\n",
              label, out.rms_error_m, out.max_error_m, out.solutions, out.epochs);
  return out;
}

// "Most NLOS satellites are rejected": every reflection that matters (>= 20 m extra path)
// rejected or at least deweighted, most rejected; the line-of-sight ones mostly kept; the
// error bounded.
void expect_handled(const NlosScore& s, double max_error_m) {
  EXPECT_EQ(s.solutions, s.epochs);
  EXPECT_LT(s.max_error_m, max_error_m);
  EXPECT_LT(s.rms_error_m, 3.0);
  for (int b = 1; b < 3; ++b) {
    ASSERT_GT(s.bins[b].total, 20) << kBinNames[b];
    EXPECT_GT(s.bins[b].rejected() + s.bins[b].deweighted(), 0.8 * s.bins[b].total)
        << kBinNames[b];
    EXPECT_GT(s.bins[b].rejected(), 0.5 * s.bins[b].total) << kBinNames[b];
  }
  EXPECT_LT(s.line_of_sight.rejected(), 0.3 * s.line_of_sight.total);
}

TEST(GnssNlos, UrbanReflectionsAreMostlyRejectedAndTheErrorStaysBounded) {
  // Default masks: the simulated reflections arrive 10 dB weaker, and the 35 dB-Hz C/N0 mask
  // already removes them.
  expect_handled(score(SppOptions{}, "default masks"), 10.0);
}

TEST(GnssNlos, WithoutTheCn0MaskRaimGateAndRobustStepCatchThem) {
  // C/N0 mask off: the reflections reach RAIM, the innovation gate and the robust step.
  SppOptions spp;
  spp.mask.min_cn0_dbhz = 0.0;
  const NlosScore s = score(spp, "no C/N0 mask");
  expect_handled(s, 10.0);
  // What the elevation mask leaves (here "masked" is elevation only), the later steps take.
  for (int b = 1; b < 3; ++b) {
    const auto count = [&](const char* r) {
      const auto f = s.bins[b].by_outcome.find(r);
      return f == s.bins[b].by_outcome.end() ? 0 : f->second;
    };
    const int reached = s.bins[b].total - count("masked");
    EXPECT_GT(count("raim") + count("gate") + count("robust"), 0.8 * reached) << kBinNames[b];
  }
}

}  // namespace
}  // namespace livgo::gnss
