// `livgo gnss summary OBS [--nav NAV ...]`: what a RINEX observation file holds, read through
// the RTKLIB adapter: epochs, span, interval, satellites and signals per system.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <set>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "core/rtklib/rtklib_adapter.hpp"

namespace livgo::cli {

namespace {

struct SummaryArgs {
  std::string obs_file;
  std::vector<std::string> nav_files;
};

void print_summary(const std::string& path, const rtk::ObservationFile& file) {
  const auto& epochs = file.epochs;
  std::vector<double> intervals;
  for (size_t i = 1; i < epochs.size(); ++i)
    intervals.push_back(diff_seconds(epochs[i].t, epochs[i - 1].t));
  std::sort(intervals.begin(), intervals.end());
  const double interval = intervals.empty() ? 0.0 : intervals[intervals.size() / 2];

  struct SystemStats {
    std::set<int> prns;
    std::set<std::string> codes;
    size_t observations = 0, with_doppler = 0, with_phase = 0, with_cn0 = 0;
  };
  std::map<GnssSystem, SystemStats> systems;
  for (const auto& epoch : epochs) {
    for (const auto& o : epoch.observations) {
      auto& s = systems[o.sat.system];
      s.prns.insert(o.sat.prn);
      s.codes.insert(o.code_string());
      ++s.observations;
      s.with_doppler += std::isfinite(o.doppler_hz);
      s.with_phase += std::isfinite(o.carrier_phase_cycles);
      s.with_cn0 += std::isfinite(o.cn0_dbhz);
    }
  }

  std::cout << path << "\n";
  if (!file.station.marker_name.empty())
    std::cout << "  marker      " << file.station.marker_name << "\n";
  if (!file.station.receiver_type.empty())
    std::cout << "  receiver    " << file.station.receiver_type << "\n";
  const auto& xyz = file.station.approx_position_ecef;
  if (xyz.norm() > 0.0) {
    char line[128];
    std::snprintf(line, sizeof(line), "  approx XYZ  %.4f %.4f %.4f m (ECEF)\n", xyz.x(), xyz.y(),
                  xyz.z());
    std::cout << line;
  }
  std::cout << "  epochs      " << epochs.size() << "\n";
  std::cout << "  first       " << epochs.front().t.to_iso_gpst() << "\n";
  std::cout << "  last        " << epochs.back().t.to_iso_gpst() << "\n";
  std::cout << "  interval    " << interval << " s (median)\n";
  for (const auto& [system, s] : systems) {
    std::string codes;
    for (const auto& c : s.codes) codes += (codes.empty() ? "" : " ") + c;
    auto percent = [&](size_t n) { return std::to_string(100 * n / std::max<size_t>(1, s.observations)); };
    std::cout << "  " << system_letter(system) << "  " << s.prns.size() << " satellites, signals "
              << codes << "; phase " << percent(s.with_phase) << "%, Doppler "
              << percent(s.with_doppler) << "%, C/N0 " << percent(s.with_cn0) << "%\n";
  }
}

}  // namespace

void register_gnss_summary_command(CLI::App& app) {
  CLI::App* gnss = nullptr;
  try {
    gnss = app.get_subcommand("gnss");
  } catch (const CLI::OptionNotFound&) {
    gnss = app.add_subcommand("gnss", "GNSS tools: summaries of observation files");
    gnss->require_subcommand(1);
  }
  auto args = std::make_shared<SummaryArgs>();
  auto* summary = gnss->add_subcommand("summary", "Summarise a RINEX observation file");
  summary->add_option("obs", args->obs_file, "RINEX observation file")->required();
  summary->add_option("--nav", args->nav_files, "RINEX navigation file(s), for GLONASS channels");
  summary->callback([args] {
    std::unique_ptr<rtk::Navigation> nav;
    if (!args->nav_files.empty())
      nav = std::make_unique<rtk::Navigation>(rtk::read_rinex_nav(args->nav_files));
    print_summary(args->obs_file, rtk::read_rinex_obs(args->obs_file, nav.get()));
  });
}

}  // namespace livgo::cli
