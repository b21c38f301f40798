// `livgo serve` end to end over loopback: a real server process, real uploads of the simulated
// 20 s campus log (ctest fixture simulate.campus_lio_log), the pipeline running in its worker.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "tests/cli/run_command.hpp"
#include "tests/server/server_process.hpp"

namespace livgo {
namespace {

namespace fs = std::filesystem;
using test::json_of;
using test::ServerProcess;

std::string log_dir() { return LIVGO_LIO_LOG; }

#define REQUIRE_LOG()                                                                        \
  do {                                                                                       \
    if (!fs::exists(log_dir() + "/log.bag")) {                                               \
      GTEST_SKIP() << log_dir() << " missing: run through ctest (fixture simulate.campus_lio_log)"; \
    }                                                                                        \
  } while (0)

std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "livgo_server_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

httplib::MultipartFormDataItems job_form(const std::string& bag_name = "log.bag") {
  return {{"files", test::read_file(log_dir() + "/log.bag"), bag_name, "application/octet-stream"},
          {"config", test::read_file(log_dir() + "/livgo.yaml"), "livgo.yaml", "application/yaml"},
          {"set", "map_output.voxel_m=0.2", "", ""},
          {"name", "campus", "", ""}};
}

std::string submit(httplib::Client& c, const httplib::MultipartFormDataItems& form) {
  const auto r = c.Post("/api/v1/jobs", form);
  if (!r || r->status != 201) return "";
  return json_of(r).value("id", "");
}

// Polls the job until `done(job)` or the timeout; returns the last state seen. Records every
// progress value to check monotonicity.
nlohmann::json poll(httplib::Client& c, const std::string& id, double timeout_s,
                    const std::function<bool(const nlohmann::json&)>& done,
                    std::vector<double>* progress = nullptr, std::vector<std::string>* states = nullptr) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  nlohmann::json job;
  while (std::chrono::steady_clock::now() < end) {
    job = json_of(c.Get("/api/v1/jobs/" + id));
    if (job.is_object() && job.contains("status")) {
      if (progress) progress->push_back(job["progress"].get<double>());
      const std::string s = job["status"]["name"];
      if (states && (states->empty() || states->back() != s)) states->push_back(s);
      if (done(job)) return job;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  return job;
}

bool finished(const nlohmann::json& j) {
  const std::string s = j["status"]["name"];
  return s == "completed" || s == "failed" || s == "canceled";
}

// TUM rows as numbers.
std::vector<std::vector<double>> tum_rows(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream l(line);
    std::vector<double> row;
    for (double v; l >> v;) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

TEST(Server, UploadRunsToCompletionAndAssetsMatchLivgoMap) {
  REQUIRE_LOG();
  const std::string data = scratch("complete");
  ServerProcess server(data + "/srv");
  ASSERT_TRUE(server.ok()) << server.log();
  auto c = server.client();
  const std::string id = submit(c, job_form());
  ASSERT_FALSE(id.empty());
  std::vector<double> progress;
  std::vector<std::string> states;
  const auto job = poll(c, id, 240, finished, &progress, &states);
  ASSERT_EQ(job["status"]["name"], "completed") << job.dump() << server.log();
  EXPECT_EQ(job["status"]["code"], 40);
  EXPECT_EQ(job["progress"], 100.0);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end())) << "progress went back";
  EXPECT_EQ(states.back(), "completed");
  EXPECT_GT(job["summary"]["frames_ok"].get<int>(), 150);

  // The same input through `livgo map`.
  const std::string cli_out = data + "/cli";
  const auto cli = test::run_livgo("map --config " + log_dir() + "/livgo.yaml --set map_output.voxel_m=0.2 --bag " +
                                   log_dir() + "/log.bag --force -o " + cli_out);
  ASSERT_EQ(cli.exit_code, 0) << cli.output;

  const auto assets = json_of(c.Get("/api/v1/jobs/" + id + "/assets"));
  std::set<std::string> names;
  for (const auto& a : assets["assets"]) names.insert(a["name"]);
  for (const char* f : {"trajectory_local.tum", "map.ply", "stats.json", "frames.csv", "livgo.yaml", "all.zip", "job.log"}) {
    EXPECT_TRUE(names.count(f)) << f;
  }
  const auto traj = c.Get("/api/v1/jobs/" + id + "/assets/trajectory_local.tum");
  ASSERT_TRUE(traj && traj->status == 200);
  const auto served = tum_rows(traj->body);
  const auto local = tum_rows(test::read_file(cli_out + "/trajectory_local.tum"));
  ASSERT_EQ(served.size(), local.size());
  ASSERT_GT(served.size(), 150u);
  double worst = 0;
  for (size_t i = 0; i < served.size(); ++i) {
    ASSERT_EQ(served[i].size(), local[i].size());
    for (size_t k = 0; k < served[i].size(); ++k) worst = std::max(worst, std::abs(served[i][k] - local[i][k]));
  }
  EXPECT_LE(worst, 1e-9);
  const auto ply = c.Get("/api/v1/jobs/" + id + "/assets/map.ply");
  ASSERT_TRUE(ply && ply->status == 200);
  EXPECT_EQ(ply->body, test::read_file(cli_out + "/map.ply")) << "map.ply differs from livgo map's";
  EXPECT_EQ(ply->get_header_value("Content-Type"), "application/ply");
  const auto yaml = c.Get("/api/v1/jobs/" + id + "/assets/livgo.yaml");
  EXPECT_EQ(yaml->body, test::read_file(cli_out + "/livgo.yaml"));

  // Range requests (resumed downloads).
  const auto part = c.Get("/api/v1/jobs/" + id + "/assets/map.ply", {{"Range", "bytes=100-1123"}});
  ASSERT_TRUE(part);
  EXPECT_EQ(part->status, 206);
  EXPECT_EQ(part->body, ply->body.substr(100, 1024));
  const auto zip = c.Get("/api/v1/jobs/" + id + "/assets/all.zip");
  ASSERT_TRUE(zip && zip->status == 200);
  EXPECT_EQ(zip->body.substr(0, 2), "PK");

  // No product shows where the server keeps its files (stats.json and run.log name inputs).
  for (const auto& a : assets["assets"]) {
    const std::string name = a["name"];
    if (name == "all.zip" || name == "map.ply") continue;
    const auto body = c.Get("/api/v1/jobs/" + id + "/assets/" + name);
    ASSERT_TRUE(body && body->status == 200) << name;
    EXPECT_EQ(body->body.find(data), std::string::npos) << name << " shows a server path";
  }
  EXPECT_NE(c.Get("/api/v1/jobs/" + id + "/assets/stats.json")->body.find("\"input\": \"log.bag\""),
            std::string::npos);

  // The log, incrementally; no server path in it.
  const auto log = json_of(c.Get("/api/v1/jobs/" + id + "/log?since=0"));
  ASSERT_GT(log["lines"].size(), 2u);
  const auto rest = json_of(c.Get("/api/v1/jobs/" + id + "/log?since=2"));
  EXPECT_EQ(rest["lines"].size() + 2, log["lines"].size());
  EXPECT_EQ(log.dump().find(data), std::string::npos) << "the log shows a server path";

  // Listing, info, metrics.
  const auto list = json_of(c.Get("/api/v1/jobs"));
  ASSERT_EQ(list["jobs"].size(), 1u);
  EXPECT_EQ(list["jobs"][0]["id"], id);
  const auto info = json_of(c.Get("/api/v1/info"));
  EXPECT_EQ(info["workers"], 1);
  EXPECT_EQ(info["queue_length"], 0);
  const auto metrics = c.Get("/metrics");
  ASSERT_TRUE(metrics && metrics->status == 200);
  EXPECT_NE(metrics->body.find("livgo_jobs{state=\"completed\"} 1"), std::string::npos) << metrics->body;
  EXPECT_NE(metrics->body.find("livgo_upload_bytes_total"), std::string::npos);

  // Delete removes the job and its folder.
  const auto del = c.Delete("/api/v1/jobs/" + id);
  ASSERT_TRUE(del && del->status == 200);
  EXPECT_EQ(c.Get("/api/v1/jobs/" + id)->status, 404);
  EXPECT_FALSE(fs::exists(data + "/srv/jobs/" + id));
}

TEST(Server, CancelMidRunStopsTheJob) {
  REQUIRE_LOG();
  const std::string data = scratch("cancel");
  ServerProcess server(data);
  ASSERT_TRUE(server.ok()) << server.log();
  auto c = server.client();
  const std::string id = submit(c, job_form());
  ASSERT_FALSE(id.empty());
  const auto running = poll(c, id, 60, [](const nlohmann::json& j) {
    return finished(j) || (j["status"]["name"] == "running" && j["progress"].get<double>() > 0.0);
  });
  ASSERT_EQ(running["status"]["name"], "running") << running.dump();
  const auto r = c.Post("/api/v1/jobs/" + id + "/cancel");
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "no response");
  const auto job = poll(c, id, 30, finished);
  EXPECT_EQ(job["status"]["name"], "canceled");
  EXPECT_EQ(job["status"]["code"], 50);
  EXPECT_LT(job["progress"].get<double>(), 100.0);
  const auto assets = json_of(c.Get("/api/v1/jobs/" + id + "/assets"));
  for (const auto& a : assets["assets"]) EXPECT_EQ(a["name"], "job.log") << "a canceled job left products";
  // Canceling a finished job is refused; restarting it runs it again to completion.
  EXPECT_EQ(c.Post("/api/v1/jobs/" + id + "/cancel")->status, 409);
  ASSERT_EQ(c.Post("/api/v1/jobs/" + id + "/restart")->status, 200);
  const auto again = poll(c, id, 240, finished);
  EXPECT_EQ(again["status"]["name"], "completed") << again.dump();
  EXPECT_EQ(again["attempts"], 2);
}

TEST(Server, RestartOfTheServerMidJobRequeuesAndCompletes) {
  REQUIRE_LOG();
  const std::string data = scratch("crash");
  std::string id;
  double progress_before = 0;
  {
    ServerProcess server(data);
    ASSERT_TRUE(server.ok()) << server.log();
    auto c = server.client();
    id = submit(c, job_form());
    ASSERT_FALSE(id.empty());
    const auto running = poll(c, id, 60, [](const nlohmann::json& j) {
      return finished(j) || j["progress"].get<double>() >= 5.0;
    });
    ASSERT_EQ(running["status"]["name"], "running") << running.dump();
    progress_before = running["progress"];
    server.stop(SIGKILL);  // a crash: nothing is cleaned up
  }
  ServerProcess server(data);
  ASSERT_TRUE(server.ok()) << server.log();
  auto c = server.client();
  std::vector<double> progress;
  const auto job = poll(c, id, 240, finished, &progress);
  EXPECT_EQ(job["status"]["name"], "completed") << job.dump() << server.log();
  EXPECT_EQ(job["attempts"], 2);
  ASSERT_FALSE(progress.empty());
  // The progress a client saw before the crash is not taken back (less the last percent, which
  // the store may not have written yet when the process died).
  EXPECT_GE(progress.front(), progress_before - 1.0);
  EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
  EXPECT_EQ(c.Get("/api/v1/jobs/" + id + "/assets/map.ply")->status, 200);
}

TEST(Server, TokenIsRequiredWhenSet) {
  const std::string data = scratch("token");
  ServerProcess server(data, {"--token", "s3cret"});
  ASSERT_TRUE(server.ok()) << server.log();
  auto anonymous = server.client();
  for (const char* path : {"/api/v1/jobs", "/api/v1/health", "/api/v1/info", "/metrics"}) {
    const auto r = anonymous.Get(path);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 401) << path;
    EXPECT_TRUE(json_of(r).contains("error"));
  }
  EXPECT_EQ(anonymous.Post("/api/v1/jobs", httplib::MultipartFormDataItems{{"name", "x", "", ""}})->status, 401);
  EXPECT_EQ(server.client("wrong").Get("/api/v1/jobs")->status, 401);
  EXPECT_EQ(server.client("s3cret").Get("/api/v1/jobs")->status, 200);
  EXPECT_EQ(anonymous.Get("/api/v1/jobs?token=s3cret")->status, 200);
  EXPECT_EQ(anonymous.Get("/")->status, 200);  // the page itself holds no data
}

TEST(Server, NonLoopbackBindWithoutTokenIsRefused) {
  const std::string data = scratch("bind");
  const auto r = test::run_livgo("serve --data " + data + " --bind 0.0.0.0 --port 0");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("needs a token"), std::string::npos) << r.output;
}

TEST(Server, PathTraversalFileNameIsRefused) {
  const std::string data = scratch("traversal");
  ServerProcess server(data);
  ASSERT_TRUE(server.ok()) << server.log();
  auto c = server.client();
  for (const char* name : {"../../etc/evil.bag", "..", ".hidden", "a/b.bag", "x\\y.bag"}) {
    const auto r = c.Post("/api/v1/jobs", httplib::MultipartFormDataItems{{"files", "data", name, ""}});
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << name;
    EXPECT_NE(json_of(r).value("error", "").find("refused"), std::string::npos) << r->body;
  }
  // The resumable path checks names too.
  const auto init = c.Post("/api/v1/jobs/init", httplib::MultipartFormDataItems{{"name", "x", "", ""}});
  ASSERT_EQ(init->status, 201);
  const std::string id = json_of(init)["id"];
  // An encoded separator is decoded before routing: no route takes it.
  EXPECT_EQ(c.Put("/api/v1/jobs/" + id + "/files/..%2F..%2Fevil", "data", "application/octet-stream")->status, 404);
  EXPECT_EQ(c.Put("/api/v1/jobs/" + id + "/files/..evil", "data", "application/octet-stream")->status, 400);
  EXPECT_EQ(c.Put("/api/v1/jobs/" + id + "/files/.profile", "data", "application/octet-stream")->status, 400);
  EXPECT_TRUE(fs::is_empty(data + "/incoming"));
  EXPECT_EQ(std::distance(fs::directory_iterator(data + "/jobs"), {}), 1);  // the init'ed one only
  for (const auto& e : fs::recursive_directory_iterator(data + "/jobs")) {
    EXPECT_FALSE(e.is_regular_file()) << e.path();
  }
  EXPECT_FALSE(fs::exists(fs::path(data).parent_path() / "evil"));
}

TEST(Server, UploadOverTheSizeLimitIsRefusedAndLeavesNothing) {
  const std::string data = scratch("limit");
  ServerProcess server(data, {"--max-upload-mb", "1"});
  ASSERT_TRUE(server.ok()) << server.log();
  auto c = server.client();
  const std::string big(2 << 20, 'x');
  const auto r = c.Post("/api/v1/jobs", httplib::MultipartFormDataItems{{"files", big, "big.bag", ""}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_TRUE(json_of(r).contains("error"));
  // Streamed without a length (chunked): refused while reading.
  httplib::Client chunked = server.client();
  size_t sent = 0;
  const auto r2 = chunked.Post(
      "/api/v1/jobs",
      [&](size_t, httplib::DataSink& sink) {
        static const std::string head =
            "--b0undary\r\nContent-Disposition: form-data; name=\"files\"; filename=\"big.bag\"\r\n\r\n";
        if (sent == 0) sink.write(head.data(), head.size());
        if (sent < (3u << 20)) {
          const std::string chunk(1 << 16, 'y');
          sent += chunk.size();
          return sink.write(chunk.data(), chunk.size());
        }
        const std::string tail = "\r\n--b0undary--\r\n";
        sink.write(tail.data(), tail.size());
        sink.done();
        return true;
      },
      "multipart/form-data; boundary=b0undary");
  if (r2) {
    EXPECT_EQ(r2->status, 413);  // (or the connection was closed under the sender)
  }
  // The resumable path: a part past the limit.
  const auto init = c.Post("/api/v1/jobs/init", httplib::MultipartFormDataItems{{"name", "x", "", ""}});
  ASSERT_EQ(init->status, 201);
  const std::string id = json_of(init)["id"];
  EXPECT_EQ(c.Put("/api/v1/jobs/" + id + "/files/big.bag", big, "application/octet-stream")->status, 413);
  EXPECT_TRUE(fs::is_empty(data + "/incoming"));
  for (const auto& e : fs::recursive_directory_iterator(data + "/jobs")) {
    EXPECT_FALSE(e.is_regular_file()) << e.path();
  }
  EXPECT_EQ(json_of(c.Get("/api/v1/health"))["status"], "ok");
}

TEST(Server, MalformedBagFailsTheJobWithAClearMessageAndTheServerKeepsServing) {
  const std::string data = scratch("malformed");
  ServerProcess server(data);
  ASSERT_TRUE(server.ok()) << server.log();
  auto c = server.client();
  std::string junk = "#ROSBAG V2.0\n";
  for (int i = 0; i < 5000; ++i) junk += static_cast<char>((i * 7919) % 256);
  const std::string id = submit(c, {{"files", junk, "broken.bag", ""}});
  ASSERT_FALSE(id.empty());
  const auto job = poll(c, id, 60, finished);
  ASSERT_EQ(job["status"]["name"], "failed") << job.dump();
  EXPECT_EQ(job["status"]["code"], 30);
  const std::string error = job["error"];
  EXPECT_NE(error.find("broken.bag"), std::string::npos) << error;
  EXPECT_EQ(error.find(data), std::string::npos) << "the message shows a server path: " << error;
  // Not a bag at all, and no bag: each its own message.
  const std::string other = submit(c, {{"files", "hello", "notes.txt", ""}});
  const auto job2 = poll(c, other, 60, finished);
  EXPECT_EQ(job2["status"]["name"], "failed");
  EXPECT_NE(job2["error"].get<std::string>().find("notes.txt"), std::string::npos) << job2.dump();
  // A configuration key that does not exist: the config check's message names it.
  const std::string bad_key = submit(c, {{"files", junk, "broken.bag", ""}, {"set", "lidar_update.no_such_key=1", "", ""}});
  const auto job3 = poll(c, bad_key, 60, finished);
  EXPECT_EQ(job3["status"]["name"], "failed");
  EXPECT_NE(job3["error"].get<std::string>().find("no_such_key"), std::string::npos) << job3.dump();
  EXPECT_EQ(json_of(c.Get("/api/v1/health"))["status"], "ok");
  EXPECT_EQ(c.Get("/api/v1/jobs")->status, 200);
  // `curl -X POST URL` sends no Content-Length: the request has no body and is answered at once
  // (httplib alone would wait for one until the client closes).
  const auto reply = test::raw_request(server.port(), "POST /api/v1/jobs/" + id + "/cancel HTTP/1.1\r\n"
                                                      "Host: 127.0.0.1\r\nConnection: close\r\n\r\n");
  EXPECT_NE(reply.find("HTTP/1.1 409"), std::string::npos) << reply;
}

TEST(Server, FinishedJobsAreRemovedAfterTheRetention) {
  const std::string data = scratch("retention");
  std::string id;
  {
    ServerProcess server(data, {"--retention-hours", "0.0001"});  // 0.36 s
    ASSERT_TRUE(server.ok()) << server.log();
    auto c = server.client();
    id = submit(c, {{"files", "hello", "notes.txt", ""}});
    ASSERT_FALSE(id.empty());
    EXPECT_EQ(poll(c, id, 60, finished)["status"]["name"], "failed");
    EXPECT_TRUE(fs::exists(data + "/jobs/" + id));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ServerProcess server(data, {"--retention-hours", "0.0001"});  // the janitor runs at start
  ASSERT_TRUE(server.ok()) << server.log();
  auto c = server.client();
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (c.Get("/api/v1/jobs/" + id)->status != 404 && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(c.Get("/api/v1/jobs/" + id)->status, 404);
  EXPECT_FALSE(fs::exists(data + "/jobs/" + id));
}

TEST(Server, ResumableUploadInitPutResumeCommit) {
  REQUIRE_LOG();
  const std::string data = scratch("resumable");
  ServerProcess server(data);
  ASSERT_TRUE(server.ok()) << server.log();
  auto c = server.client();
  const auto init = c.Post("/api/v1/jobs/init", httplib::MultipartFormDataItems{
      {"config", test::read_file(log_dir() + "/livgo.yaml"), "livgo.yaml", ""},
      {"set", "map_output.voxel_m=0.2", "", ""}});
  ASSERT_EQ(init->status, 201) << init->body;
  const std::string id = json_of(init)["id"];
  EXPECT_EQ(json_of(c.Get("/api/v1/jobs/" + id))["status"]["name"], "uploading");
  const std::string bag = test::read_file(log_dir() + "/log.bag");
  const size_t half = bag.size() / 2;
  const std::string url = "/api/v1/jobs/" + id + "/files/log.bag";
  ASSERT_EQ(c.Put(url + "?offset=0", bag.substr(0, half), "application/octet-stream")->status, 200);
  // A client that lost track: wrong offset is refused and told where to resume.
  const auto wrong = c.Put(url + "?offset=5", bag.substr(5, 1000), "application/octet-stream");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 409);
  EXPECT_NE(json_of(wrong)["error"].get<std::string>().find(std::to_string(half)), std::string::npos) << wrong->body;
  const auto files = json_of(c.Get("/api/v1/jobs/" + id + "/files"));
  ASSERT_EQ(files["files"].size(), 1u);
  const size_t stored = files["files"][0]["size"];
  EXPECT_EQ(stored, half);
  ASSERT_EQ(c.Put(url + "?offset=" + std::to_string(stored), bag.substr(stored), "application/octet-stream")->status, 200);
  EXPECT_EQ(test::read_file(data + "/jobs/" + id + "/inputs/log.bag"), bag);
  const auto commit = c.Post("/api/v1/jobs/" + id + "/commit");
  ASSERT_EQ(commit->status, 200) << commit->body;
  const auto job = poll(c, id, 240, finished);
  EXPECT_EQ(job["status"]["name"], "completed") << job.dump();
  // Files cannot be added after commit.
  EXPECT_EQ(c.Put(url + "?offset=0", "x", "application/octet-stream")->status, 409);
}

}  // namespace
}  // namespace livgo
