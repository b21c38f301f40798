// End to end on the livgo executable: `livgo inspect` on a simulated log and on the shared real
// RINEX recordings, and the simulator's bag read back through RosbagSource against the RINEX
// files the simulator wrote from the same data.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/config.hpp"
#include "core/rig.hpp"
#include "ingest/merged_stream.hpp"
#include "ingest/rinex_source.hpp"
#include "ingest/rosbag_source.hpp"
#include "tests/cli/run_command.hpp"
#include "tests/ingest/ingest_test_util.hpp"
#include "tests/test_data.hpp"

namespace livgo::ingest {
namespace {

namespace fs = std::filesystem;
using livgo::test::run_livgo;

// One simulated log per test process (3 s of campus: every sensor), in a folder of its own
// (ctest runs cases in parallel processes) that goes away with the process.
struct SimulatedLog {
  fs::path dir = fs::temp_directory_path() /
                 ("livgo_ingest_cli_sim_" + std::to_string(static_cast<long>(getpid())));
  SimulatedLog() {
    const auto r = run_livgo("simulate --scenario campus --duration 3 --force -o " + dir.string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
  }
  ~SimulatedLog() {
    std::error_code ignored;
    fs::remove_all(dir, ignored);
  }
};

const fs::path& simulated_log() {
  static const SimulatedLog log;
  return log.dir;
}

nlohmann::json inspect_json(const std::string& files) {
  const auto r = run_livgo("inspect --json " + files);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  try {
    return nlohmann::json::parse(r.output);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << e.what() << "\n" << r.output;
    return {};
  }
}

RigOptions rig_of(const fs::path& livgo_yaml) {
  const Config config = Config::load_file(livgo_yaml.string());
  return config.get<RigOptions>("rig");
}

TEST(IngestSimulatorLog, BagMatchesTheSimulatorsRinexAndCounts) {
  const fs::path dir = simulated_log();
  const RigOptions rig = rig_of(dir / "livgo.yaml");
  RosbagSource bag((dir / "log.bag").string(), RosbagSourceOptions::from_rig(rig));
  std::map<std::string, std::size_t> kinds;
  std::vector<GnssEpoch> bag_epochs;
  std::vector<rtk::KeplerEphemeris> bag_kepler;
  while (auto m = bag.next()) {
    ++kinds[kind_name(m->data)];
    if (auto* e = std::get_if<GnssEpoch>(&m->data)) bag_epochs.push_back(*e);
    if (auto* e = std::get_if<rtk::KeplerEphemeris>(&m->data)) bag_kepler.push_back(*e);
    if (auto* image = std::get_if<Image>(&m->data)) {
      EXPECT_TRUE(image->valid());
      EXPECT_EQ(image->width, rig.camera.width);
      EXPECT_EQ(image->height, rig.camera.height);
    }
    if (auto* scan = std::get_if<LidarScan>(&m->data)) {
      EXPECT_GT(scan->points.size(), 1000u);
    }
  }
  EXPECT_EQ(bag.summary().total_dropped(), 0u);
  EXPECT_TRUE(bag.summary().errors.empty());
  EXPECT_EQ(kinds["imu"], 601u);  // 200 Hz over [0, 3] s
  EXPECT_EQ(kinds["lidar"], 30u);
  EXPECT_EQ(kinds["image"], 31u);
  EXPECT_EQ(kinds["fix"], kinds["gnss_epoch"]);
  EXPECT_EQ(kinds["iono"], 1u);

  // The same GNSS data as the RINEX files: every epoch, satellite and signal.
  RinexNavSource nav({(dir / "gnss.nav").string()});
  RinexObsSource obs((dir / "gnss.obs").string(), &nav.navigation());
  std::vector<GnssEpoch> rinex_epochs;
  while (auto m = obs.next()) rinex_epochs.push_back(std::get<GnssEpoch>(m->data));
  ASSERT_EQ(bag_epochs.size(), rinex_epochs.size());
  for (std::size_t i = 0; i < bag_epochs.size(); ++i) {
    EXPECT_EQ(bag_epochs[i].t, rinex_epochs[i].t);
    std::map<std::string, const GnssObservation*> by_signal;
    for (const auto& o : rinex_epochs[i].observations)
      by_signal[o.sat.to_string() + o.code_string()] = &o;
    ASSERT_EQ(bag_epochs[i].observations.size(), by_signal.size()) << i;
    for (const auto& o : bag_epochs[i].observations) {
      const auto it = by_signal.find(o.sat.to_string() + o.code_string());
      ASSERT_NE(it, by_signal.end()) << o.sat.to_string() << o.code_string();
      const GnssObservation& r = *it->second;
      EXPECT_EQ(std::isnan(o.pseudorange_m), std::isnan(r.pseudorange_m));
      if (!std::isnan(r.pseudorange_m)) {
        EXPECT_NEAR(o.pseudorange_m, r.pseudorange_m, 1e-3);
      }
      EXPECT_EQ(std::isnan(o.carrier_phase_cycles), std::isnan(r.carrier_phase_cycles));
      if (!std::isnan(r.carrier_phase_cycles)) {
        EXPECT_NEAR(o.carrier_phase_cycles, r.carrier_phase_cycles, 1e-3);
      }
      if (!std::isnan(r.doppler_hz)) {
        EXPECT_NEAR(o.doppler_hz, r.doppler_hz, 1e-3);
      }
      EXPECT_NEAR(o.frequency_hz, r.frequency_hz, 1e-3);
      EXPECT_EQ(o.lli & kLliSlip, r.lli & kLliSlip);
    }
  }
  // Ephemerides: the simulator rounds them to what RINEX keeps, so the orbits are identical.
  std::map<std::string, rtk::KeplerEphemeris> rinex_kepler;
  while (auto m = nav.next()) {
    if (auto* e = std::get_if<rtk::KeplerEphemeris>(&m->data))
      rinex_kepler[e->sat.to_string() + std::to_string(e->toe.ns())] = *e;
  }
  ASSERT_EQ(bag_kepler.size(), rinex_kepler.size());
  for (const auto& e : bag_kepler) {
    const auto it = rinex_kepler.find(e.sat.to_string() + std::to_string(e.toe.ns()));
    ASSERT_NE(it, rinex_kepler.end()) << e.sat.to_string();
    EXPECT_EQ(e.toc, it->second.toc);
    EXPECT_EQ(e.A, it->second.A);
    EXPECT_EQ(e.e, it->second.e);
    EXPECT_EQ(e.M0, it->second.M0);
    EXPECT_EQ(e.af0, it->second.af0);
    EXPECT_EQ(e.week, it->second.week);
    EXPECT_EQ(e.toe_tow, it->second.toe_tow);
  }
}

TEST(IngestSimulatorLog, MergedStreamOverBagAndRinexIsOrdered) {
  const fs::path dir = simulated_log();
  const RigOptions rig = rig_of(dir / "livgo.yaml");
  MergedStream stream;
  stream.add(std::make_unique<RosbagSource>((dir / "log.bag").string(),
                                            RosbagSourceOptions::from_rig(rig)));
  stream.add(std::make_unique<RinexObsSource>((dir / "gnss.obs").string()));
  Time last;
  std::size_t n = 0;
  while (auto m = stream.next()) {
    if (n++ > 0) {
      ASSERT_LE(last, m->t);
    }
    last = m->t;
  }
  const auto summaries = stream.summaries();
  ASSERT_EQ(summaries.size(), 2u);
  EXPECT_EQ(summaries[0].total_dropped(), 0u);
  EXPECT_EQ(n, summaries[0].total_delivered() + summaries[1].total_delivered());
}

TEST(IngestSimulatorLog, UrbanPointCloud2WithPerPointTimeAndRing) {
  const fs::path dir = fs::temp_directory_path() /
                       ("livgo_ingest_cli_urban_" + std::to_string(static_cast<long>(getpid())));
  const auto r = run_livgo(
      "simulate --scenario urban --duration 1 --set scenario.camera=false "
      "--force -o " +
      dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const RigOptions rig = rig_of(dir / "livgo.yaml");
  EXPECT_EQ(rig.topics.lidar_type, LidarMessageType::pointcloud2);
  RosbagSource bag((dir / "log.bag").string(), RosbagSourceOptions::from_rig(rig));
  std::size_t scans = 0;
  while (auto m = bag.next()) {
    const auto* scan = std::get_if<LidarScan>(&m->data);
    if (!scan) continue;
    ++scans;
    std::uint16_t max_ring = 0;
    float max_time = 0.f;
    for (const auto& p : scan->points) {
      max_ring = std::max(max_ring, p.ring);
      max_time = std::max(max_time, p.time_offset);
      ASSERT_GE(p.time_offset, 0.f);
    }
    EXPECT_GT(max_ring, 16);  // a 32-line spinning LiDAR
    EXPECT_GT(max_time, 0.05f);
    EXPECT_LE(max_time, 0.1001f);  // one revolution at 10 Hz
  }
  EXPECT_EQ(scans, 10u);
  EXPECT_EQ(bag.summary().total_dropped(), 0u);
  std::error_code ignored;
  fs::remove_all(dir, ignored);
}

TEST(InspectCommand, SimulatedLogTextAndJson) {
  const fs::path dir = simulated_log();
  const auto text = run_livgo("inspect " + (dir / "log.bag").string());
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("/livox/avia/imu"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("sensor_msgs/Imu"), std::string::npos);
  EXPECT_NE(text.output.find("gnss epochs"), std::string::npos);

  const auto j = inspect_json((dir / "log.bag").string() + " " + (dir / "gnss.obs").string() + " " +
                              (dir / "gnss.nav").string());
  ASSERT_EQ(j["sources"].size(), 3u);
  const auto& bag = j["sources"][0];
  EXPECT_EQ(bag["format"], "rosbag1");
  std::map<std::string, nlohmann::json> topics;
  for (const auto& t : bag["topics"]) topics[t["topic"].get<std::string>()] = t;
  ASSERT_TRUE(topics.count("/livox/avia/imu"));
  EXPECT_EQ(topics["/livox/avia/imu"]["type"], "sensor_msgs/Imu");
  EXPECT_EQ(topics["/livox/avia/imu"]["count"], 601);
  EXPECT_NEAR(topics["/livox/avia/imu"]["rate_hz"].get<double>(), 200.0, 0.5);
  EXPECT_NEAR(topics["/livox/avia/imu"]["max_gap_s"].get<double>(), 0.005, 1e-4);
  EXPECT_EQ(topics["/livox/avia/lidar"]["count"], 30);
  // Ephemerides arrive as one burst: no rate rather than a quotient over nanoseconds.
  ASSERT_TRUE(topics.count("/ublox_driver/ephem"));
  EXPECT_LT(topics["/ublox_driver/ephem"]["rate_hz"].get<double>(), 1000.0);
  EXPECT_EQ(topics["/livox/avia/lidar"]["type"], "livox_ros_driver/CustomMsg");
  const auto& obs = j["sources"][1];
  EXPECT_EQ(obs["format"], "rinex_obs");
  EXPECT_EQ(obs["gnss"]["epochs"], bag["gnss"]["epochs"]);
  EXPECT_EQ(obs["gnss"]["satellites"], bag["gnss"]["satellites"]);
  EXPECT_EQ(obs["gnss"]["observations_without_ephemeris"], 0);
  for (const char* s : {"G", "R", "E", "C"}) EXPECT_GT(obs["gnss"]["satellites"][s], 0) << s;
  EXPECT_LT(obs["start_gpst_s"].get<double>(), obs["end_gpst_s"].get<double>());
  const auto& nav = j["sources"][2];
  EXPECT_EQ(nav["format"], "rinex_nav");
  EXPECT_EQ(nav["gnss"]["ephemerides"], bag["gnss"]["ephemerides"]);
  EXPECT_FALSE(topics["/livox/avia/imu"].contains("decoded"));  // only with --decode
}

TEST(InspectCommand, DecodeReadsTheRigTopicsAsMapDoes) {
  const fs::path dir = simulated_log();
  const std::string bag = (dir / "log.bag").string();
  const std::string config = " -c " + (dir / "livgo.yaml").string();
  const auto j = inspect_json("--decode " + bag + config);
  std::map<std::string, nlohmann::json> topics;
  for (const auto& t : j["sources"][0]["topics"]) topics[t["topic"].get<std::string>()] = t;
  for (const char* topic : {"/livox/avia/imu", "/livox/avia/lidar", "/ublox_driver/range_meas"}) {
    ASSERT_TRUE(topics[topic].contains("decoded")) << topic;
    const auto& d = topics[topic]["decoded"];
    EXPECT_EQ(d["read"], topics[topic]["count"]) << topic;
    EXPECT_EQ(d["delivered"], topics[topic]["count"]) << topic;
    EXPECT_TRUE(d["dropped"].empty()) << topic;
  }
  const auto text = run_livgo("inspect --decode " + bag + config);
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("decoded      /livox/avia/imu: 601 of 601 delivered"),
            std::string::npos)
      << text.output;
}

TEST(InspectCommand, RealRinexCounts) {
  LIVGO_REQUIRE_SHARED_DATA("gnss/septentrio_static/rover.obs");
  const std::string geonet = livgo::test::shared_data("gnss/geonet_0759_static/07590920.05o");
  const std::string septentrio = livgo::test::shared_data("gnss/septentrio_static/rover.obs");
  const auto j = inspect_json(geonet + " " + septentrio);
  ASSERT_EQ(j["sources"].size(), 2u);
  EXPECT_EQ(j["sources"][0]["gnss"]["epochs"], 120);
  EXPECT_EQ(j["sources"][0]["gnss"]["satellites"].size(), 1u);
  EXPECT_GT(j["sources"][0]["gnss"]["satellites"]["G"], 0);
  EXPECT_EQ(j["sources"][1]["gnss"]["epochs"], 301);
  EXPECT_EQ(j["sources"][1]["gnss"]["satellites"].size(), 5u);

  const auto text = run_livgo("inspect " + geonet + " " + septentrio);
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("gnss epochs  120"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("gnss epochs  301"), std::string::npos) << text.output;
}

TEST(InspectCommand, ErrorsNameTheFile) {
  const fs::path dir = test::fresh_dir("cli_errors");
  const fs::path junk = dir / "junk.dat";
  std::ofstream(junk) << "hello, not a log\n";
  const auto r = run_livgo("inspect " + junk.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(junk.string()), std::string::npos) << r.output;
  const auto usage = run_livgo("inspect");
  EXPECT_EQ(usage.exit_code, 2) << usage.output;
}

}  // namespace
}  // namespace livgo::ingest
