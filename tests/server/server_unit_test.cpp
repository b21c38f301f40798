// The service's parts without a server: names, input detection, the job store's persistence
// and ordering, log slicing and path scrubbing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/logging.hpp"
#include "server/job_files.hpp"
#include "server/job_log.hpp"
#include "server/job_store.hpp"

namespace livgo::server {
namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "livgo_server_unit" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(FileNames, SafeNamesPassOthersAreRefused) {
  for (const char* ok : {"log.bag", "rover_2024-06-24.obs", "a+b_c.23n", "X"}) {
    EXPECT_EQ(sanitize_file_name(ok).value_or(""), ok);
  }
  for (const char* bad : {"", ".", "..", "../x", "a/b", "a\\b", ".hidden", "x..y", "a b", "é.bag", "a\nb",
                          "con:1"}) {
    EXPECT_FALSE(sanitize_file_name(bad)) << bad;
  }
  EXPECT_FALSE(sanitize_file_name(std::string(129, 'a')));
}

TEST(InputKinds, DetectedByContent) {
  const std::string dir = scratch("kinds");
  write(dir + "/a", "#ROSBAG V2.0\n....");
  write(dir + "/b", std::string("\xB5\x62\x02\x15", 4));
  write(dir + "/c", "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n");
  write(dir + "/d", "     3.04           N: GNSS NAV DATA    M                   RINEX VERSION / TYPE\n");
  write(dir + "/e", "     2.10           N: GPS NAV DATA                         RINEX VERSION / TYPE\n");
  write(dir + "/f", "hello");
  write(dir + "/g", "");
  EXPECT_EQ(detect_input_kind(dir + "/a"), InputKind::rosbag);
  EXPECT_EQ(detect_input_kind(dir + "/b"), InputKind::ubx);
  EXPECT_EQ(detect_input_kind(dir + "/c"), InputKind::rinex_obs);
  EXPECT_EQ(detect_input_kind(dir + "/d"), InputKind::rinex_nav);
  EXPECT_EQ(detect_input_kind(dir + "/e"), InputKind::rinex_nav);
  EXPECT_EQ(detect_input_kind(dir + "/f"), InputKind::unknown);
  EXPECT_EQ(detect_input_kind(dir + "/g"), InputKind::unknown);
  EXPECT_EQ(detect_input_kind(dir + "/missing"), InputKind::unknown);
}

TEST(JobStore, PersistsOrdersAndRequeuesInterruptedJobs) {
  const std::string dir = scratch("store");
  std::string first, second;
  {
    JobStore store(dir + "/jobs.sqlite");
    first = store.create("one", {{{"a.bag", 10}}, false, "", {"x.y=1"}}, JobState::queued, 100.0).id;
    second = store.create("two", {}, JobState::queued, 101.0).id;
    EXPECT_NE(first, second);
    EXPECT_EQ(store.queue_length(), 2u);
    const auto claimed = store.claim_next(102.0);
    ASSERT_TRUE(claimed);
    EXPECT_EQ(claimed->id, first);  // queue order
    EXPECT_EQ(claimed->attempts, 1);
    store.set_progress(first, 40.0, "mapping");
    store.set_progress(first, 30.0, "mapping");  // never back
    EXPECT_EQ(store.get(first)->progress, 40.0);
    EXPECT_EQ(store.list().front().id, second);  // newest first
    // the process dies here with `first` running
  }
  JobStore store(dir + "/jobs.sqlite");
  const auto reopened = store.get(first);
  ASSERT_TRUE(reopened);
  EXPECT_EQ(reopened->state, JobState::running);
  EXPECT_EQ(reopened->request.files.at(0).name, "a.bag");
  EXPECT_EQ(reopened->request.overrides, std::vector<std::string>{"x.y=1"});
  EXPECT_EQ(reopened->progress, 40.0);
  EXPECT_EQ(store.requeue_interrupted(), 1u);
  const auto again = store.claim_next(200.0);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->id, first);
  EXPECT_EQ(again->attempts, 2);
  store.set_progress(first, 20.0, "mapping");
  EXPECT_EQ(store.get(first)->progress, 40.0) << "a rerun does not take back shown progress";
  store.finish(first, JobState::completed, "", "{\"frames\":3}", 210.0);
  EXPECT_EQ(store.get(first)->progress, 100.0);
  EXPECT_EQ(store.expired(211.0, 0.0), std::vector<std::string>{first});
  EXPECT_TRUE(store.expired(209.0, 0.0).empty());
  EXPECT_FALSE(store.requeue(second)) << "a queued job is not re-queued";
  EXPECT_TRUE(store.requeue(first));
  EXPECT_EQ(store.get(first)->progress, 0.0);
  store.remove(first);
  EXPECT_FALSE(store.get(first));
  EXPECT_EQ(store.counts()[JobState::queued], 1u);
}

TEST(JobStore, UnwritableDatabaseIsAClearError) {
  EXPECT_THROW(JobStore("/proc/no/such/dir/jobs.sqlite"), Error);
}

TEST(JobLog, SlicesAndScrubs) {
  const std::string dir = scratch("log");
  write(dir + "/job.log", "a\nb\nc\npartial");
  auto s = read_log_lines(dir + "/job.log", 0, 2);
  EXPECT_EQ(s.lines, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(s.next, 2u);
  s = read_log_lines(dir + "/job.log", 2, 100);
  EXPECT_EQ(s.lines, std::vector<std::string>{"c"});  // the unterminated line waits
  EXPECT_EQ(s.next, 3u);
  s = read_log_lines(dir + "/job.log", 10, 100);
  EXPECT_TRUE(s.lines.empty());
  EXPECT_EQ(read_log_lines(dir + "/none.log", 0, 10).lines.size(), 0u);
  EXPECT_EQ(scrub_paths("/data/jobs/ab/inputs/x.bag: bad; /data/jobs/ab/y", {"/data/jobs/ab/", "/data/jobs/ab/inputs/"}),
            "x.bag: bad; y");
}

TEST(Presets, FullAndPartialAndFlattened) {
  const std::string dir = scratch("presets");
  fs::create_directories(dir + "/presets");
  write(dir + "/full.yaml", "rig: {}\n");
  write(dir + "/presets/part.yaml", "voxel_map:\n  voxel_size: 1.0\nlidar_update:\n  min_information: 5000\n"
                                    "gnss:\n  outages: [1, 2]\n");
  PresetCatalog catalog(dir);
  EXPECT_EQ(catalog.names(), (std::vector<std::string>{"full", "part"}));
  ASSERT_TRUE(catalog.find("full"));
  EXPECT_FALSE(catalog.find("full")->partial);
  ASSERT_TRUE(catalog.find("part"));
  EXPECT_TRUE(catalog.find("part")->partial);
  EXPECT_FALSE(catalog.find("../full"));
  EXPECT_FALSE(catalog.find("none"));
  EXPECT_EQ(flatten_yaml(dir + "/presets/part.yaml"),
            (std::vector<std::string>{"voxel_map.voxel_size=1.0", "lidar_update.min_information=5000",
                                      "gnss.outages=[1, 2]"}));
  write(dir + "/bad.yaml", "a: [\n");
  EXPECT_THROW(flatten_yaml(dir + "/bad.yaml"), Error);
}

}  // namespace
}  // namespace livgo::server
