// `livgo inspect FILE... [--json]`: what ROS1 bags, RINEX files and u-blox logs hold, per bag
// topic and per GNSS source, before any processing.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/program_options.hpp"
#include "core/time.hpp"
#include "ingest/inspect.hpp"

namespace livgo::cli {

namespace {

struct InspectArgs {
  std::vector<std::string> files;
  bool json = false;
  bool decode = false;
  ConfigArgs config;
};

nlohmann::json gnss_json(const ingest::GnssStats& g) {
  nlohmann::json j;
  j["epochs"] = g.epochs;
  j["observations"] = g.observations;
  nlohmann::json sats = nlohmann::json::object();
  for (const auto& [letter, prns] : g.satellites) sats[std::string(1, letter)] = prns.size();
  j["satellites"] = sats;
  j["signals"] = g.signals;
  j["lli"] = g.lli;
  j["slips"] = g.slips;
  nlohmann::json ephs = nlohmann::json::object();
  for (const auto& [letter, n] : g.ephemerides) ephs[std::string(1, letter)] = n;
  j["ephemerides"] = ephs;
  if (g.checked_ephemerides) {
    j["observations_without_ephemeris"] = g.observations_without_ephemeris;
    j["satellites_without_ephemeris"] = g.satellites_without_ephemeris;
  }
  return j;
}

nlohmann::json report_json(const std::vector<ingest::SourceReport>& reports) {
  nlohmann::json sources = nlohmann::json::array();
  for (const auto& r : reports) {
    nlohmann::json s;
    s["path"] = r.path;
    s["format"] = r.format;
    s["start_gpst_s"] = r.start_gpst_s ? nlohmann::json(*r.start_gpst_s) : nlohmann::json();
    s["end_gpst_s"] = r.end_gpst_s ? nlohmann::json(*r.end_gpst_s) : nlohmann::json();
    nlohmann::json topics = nlohmann::json::array();
    for (const auto& t : r.topics) {
      nlohmann::json topic = {{"topic", t.topic},
                              {"type", t.type},
                              {"count", t.count},
                              {"rate_hz", t.rate_hz},
                              {"start_gpst_s", t.start_gpst_s},
                              {"end_gpst_s", t.end_gpst_s},
                              {"max_gap_s", t.max_gap_s}};
      if (t.decoded) {
        topic["decoded"] = {{"read", t.decoded->read},
                            {"delivered", t.decoded->delivered},
                            {"dropped", t.decoded->dropped},
                            {"removed", t.decoded->removed}};
      }
      topics.push_back(topic);
    }
    s["topics"] = topics;
    if (!r.gnss.empty()) s["gnss"] = gnss_json(r.gnss);
    s["errors"] = r.errors;
    sources.push_back(s);
  }
  return nlohmann::json{{"sources", sources}};
}

std::string iso(double gpst_s) { return Time::from_seconds(gpst_s).to_iso_gpst().substr(0, 23); }

void print_text(const std::vector<ingest::SourceReport>& reports) {
  char line[512];
  for (const auto& r : reports) {
    std::cout << r.path << " (" << r.format << ")\n";
    if (r.start_gpst_s && r.end_gpst_s) {
      std::snprintf(line, sizeof line, "  span         %s .. %s GPST (%.1f s)\n",
                    iso(*r.start_gpst_s).c_str(), iso(*r.end_gpst_s).c_str(),
                    *r.end_gpst_s - *r.start_gpst_s);
      std::cout << line;
    }
    if (!r.topics.empty()) {
      std::snprintf(line, sizeof line, "  %-40s %-32s %8s %9s %10s\n", "topic", "type", "count",
                    "rate_hz", "max_gap_s");
      std::cout << line;
      for (const auto& t : r.topics) {
        std::snprintf(line, sizeof line, "  %-40s %-32s %8zu %9.2f %10.3f\n", t.topic.c_str(),
                      t.type.c_str(), t.count, t.rate_hz, t.max_gap_s);
        std::cout << line;
      }
      for (const auto& t : r.topics) {
        if (!t.decoded) continue;
        std::cout << "  decoded      " << t.topic << ": " << t.decoded->delivered << " of "
                  << t.decoded->read << " delivered";
        for (const auto& [reason, n] : t.decoded->dropped)
          std::cout << "; dropped " << n << " (" << reason << ")";
        for (const auto& [reason, n] : t.decoded->removed)
          std::cout << "; removed " << n << " parts (" << reason << ")";
        std::cout << "\n";
      }
    }
    const auto& g = r.gnss;
    if (!g.empty()) {
      if (g.epochs > 0) {
        std::cout << "  gnss epochs  " << g.epochs << " (" << g.observations << " observations)\n";
        std::cout << "  satellites  ";
        for (const auto& [letter, prns] : g.satellites)
          std::cout << " " << letter << ":" << prns.size();
        std::cout << "\n  signals     ";
        for (const auto& s : g.signals) std::cout << " " << s;
        std::cout << "\n  lli          " << g.lli << " (slips " << g.slips << ")\n";
      }
      if (!g.ephemerides.empty()) {
        std::cout << "  ephemerides ";
        for (const auto& [letter, n] : g.ephemerides) std::cout << " " << letter << ":" << n;
        std::cout << "\n";
      }
      if (g.checked_ephemerides && !g.satellites_without_ephemeris.empty()) {
        std::cout << "  no ephemeris " << g.satellites_without_ephemeris.size() << " satellites, "
                  << g.observations_without_ephemeris << " observations\n";
      }
    }
    for (const auto& e : r.errors) std::cout << "  warning      " << e << "\n";
  }
}

}  // namespace

void register_inspect_command(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  auto* cmd = app.add_subcommand(
      "inspect", "What ROS1 bags, RINEX files and u-blox logs hold (topics, rates, GNSS content)");
  cmd->add_option("files", args->files, "ROS1 bag, RINEX observation/navigation or UBX files")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("--json", args->json, "machine-readable output");
  cmd->add_flag("--decode", args->decode,
                "also decode every message of the rig's topics as `livgo map` reads them (-c "
                "selects the rig), counting corrupt and unusable ones; a full read of each bag");
  args->config.add_to(*cmd);
  cmd->callback([args] {
    const ProgramOptions options =
        load_program_options(args->config.config_file, args->config.overrides);
    ingest::InspectOptions inspect;
    inspect.time = options.rig().time;
    if (args->decode) inspect.decode = ingest::RosbagSourceOptions::from_rig(options.rig());
    const auto reports = ingest::inspect_files(args->files, inspect);
    if (args->json) {
      std::cout << report_json(reports).dump(2) << "\n";
    } else {
      print_text(reports);
    }
  });
}

}  // namespace livgo::cli
