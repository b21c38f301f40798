#include "server/http_api.hpp"

#include <httplib.h>

#include <filesystem>
#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>
#include <nlohmann/json.hpp>

#include "server/job_log.hpp"

namespace fs = std::filesystem;
using httplib::Request;
using httplib::Response;

namespace livgo::server {

namespace {

constexpr const char* kJobPath = R"(/api/v1/jobs/([0-9a-f]{16}))";
constexpr size_t kMaxFieldBytes = 64 * 1024;
// Multipart framing and text fields on top of the files' bytes.
constexpr unsigned long long kMultipartSlack = 1ULL << 20;

void send_json(Response& res, int status, const nlohmann::json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void send_error(Response& res, int status, const std::string& message) {
  send_json(res, status, {{"error", message}});
}

// A refused request whose body was not read: the connection cannot be reused.
void send_error_closing(Response& res, int status, const std::string& message) {
  send_error(res, status, message);
  res.set_header("Connection", "close");
}

std::string status_text(int status) {
  switch (status) {
    case 400: return "bad request";
    case 401: return "authentication required";
    case 404: return "not found";
    case 405: return "method not allowed";
    case 413: return "payload too large";
    case 414: return "URI too long";
    case 416: return "range not satisfiable";
    default: return "HTTP " + std::to_string(status);
  }
}

// Refuses an upload before storing any of it. A modest body (`unread` bytes) is read and dropped
// so that a client which sends the whole body before reading the reply still sees the answer; a
// large one closes the connection instead of reading gigabytes.
void refuse_upload(const httplib::ContentReader& read, bool multipart, unsigned long long unread,
                   Response& res, int status, const std::string& message) {
  constexpr unsigned long long kDrainLimit = 64ULL << 20;
  if (unread > kDrainLimit) return send_error_closing(res, status, message);
  const auto drop = [](const char*, size_t) { return true; };
  const bool drained = multipart ? read([](const httplib::MultipartFormData&) { return true; }, drop) : read(drop);
  if (drained) {
    send_error(res, status, message);
  } else {
    send_error_closing(res, status, message);
  }
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// Streams one multipart upload into a staging folder: data files under inputs/, the YAML under
// config.yaml, small text fields in memory. Refusals set status and message and stop the read.
class MultipartUpload {
 public:
  MultipartUpload(std::string inputs_dir, std::string config_path, unsigned long long limit,
                  bool allow_data_files)
      : inputs_dir_(std::move(inputs_dir)), config_path_(std::move(config_path)), limit_(limit),
        allow_data_files_(allow_data_files) {}

  bool on_part(const httplib::MultipartFormData& part) {
    close_file();
    field_ = nullptr;
    if (!part.filename.empty() || part.name == "files") {
      if (part.name == "files") {
        if (!allow_data_files_) return refuse(400, "this request takes no data files (upload them with PUT .../files/NAME)");
        const auto name = sanitize_file_name(fs::path(part.filename).filename() == part.filename ? part.filename : "");
        if (!name) {
          return refuse(400, "file name '" + part.filename +
                                 "' refused: use 1-128 letters, digits, '.', '-', '_' or '+', no path, not starting with '.'");
        }
        for (const auto& f : files) {
          if (f.name == *name) return refuse(400, "file name '" + *name + "' given twice");
        }
        files.push_back({*name, 0});
        return open(inputs_dir_ + "/" + *name, &files.back().size);
      }
      if (part.name == "config") {
        if (has_config) return refuse(400, "more than one config file");
        has_config = true;
        return open(config_path_, &config_bytes_);
      }
      return refuse(400, "unknown file field '" + part.name + "' (expected files or config)");
    }
    if (part.name != "name" && part.name != "preset" && part.name != "set") {
      return refuse(400, "unknown field '" + part.name + "' (expected files, config, preset, set, name)");
    }
    fields[part.name].emplace_back();
    field_ = &fields[part.name].back();
    return true;
  }

  bool on_data(const char* data, size_t n) {
    if (field_) {
      if (field_->size() + n > kMaxFieldBytes) return refuse(400, "a text field is longer than 64 KiB");
      field_->append(data, n);
      return true;
    }
    if (!out_.is_open()) return refuse(400, "data outside a form part");
    bytes += n;
    if (bytes > limit_) {
      return refuse(413, "upload larger than the limit of " + std::to_string(limit_) + " bytes");
    }
    *current_size_ += n;
    out_.write(data, static_cast<std::streamsize>(n));
    if (!out_) return refuse(507, "cannot store the upload (disk full?)");
    return true;
  }

  bool finish() {
    close_file();
    if (status == 0 && !out_ok_) return refuse(507, "cannot store the upload (disk full?)");
    return status == 0;
  }

  std::string field(const std::string& name) const {
    const auto it = fields.find(name);
    return it == fields.end() || it->second.empty() ? "" : it->second.front();
  }

  int status = 0;
  std::string error;
  std::vector<InputFile> files;
  bool has_config = false;
  std::map<std::string, std::vector<std::string>> fields;
  unsigned long long bytes = 0;

 private:
  bool refuse(int code, std::string message) {
    if (status == 0) {
      status = code;
      error = std::move(message);
    }
    close_file();
    return false;
  }
  bool open(const std::string& path, unsigned long long* size) {
    // httplib hands over 4 KiB pieces; a large buffer turns them into few writes.
    out_.rdbuf()->pubsetbuf(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    out_.open(path, std::ios::binary | std::ios::trunc);
    current_size_ = size;
    if (!out_) return refuse(500, "cannot store the upload");
    return true;
  }
  void close_file() {
    if (!out_.is_open()) return;
    out_.close();
    if (out_.fail()) out_ok_ = false;
  }

  std::string inputs_dir_, config_path_;
  unsigned long long limit_;
  bool allow_data_files_;
  std::vector<char> buffer_ = std::vector<char>(1 << 20);
  std::ofstream out_;
  unsigned long long* current_size_ = nullptr;
  unsigned long long config_bytes_ = 0;
  std::string* field_ = nullptr;
  bool out_ok_ = true;
};

std::string random_hex(size_t n) {
  std::random_device rd;
  std::string s(n, '0');
  for (auto& c : s) c = "0123456789abcdef"[rd() % 16];
  return s;
}

class Routes {
 public:
  explicit Routes(ApiContext& c) : c_(c) {}

  void install(httplib::Server& s) {
    s.set_pre_routing_handler([this](const Request& req, Response& res) { return authorize(req, res); });
    s.set_logger([this](const Request&, const Response& res) {
      std::lock_guard lock(c_.metrics.mutex);
      ++c_.metrics.responses_by_status[res.status];
    });
    s.set_error_handler(httplib::Server::HandlerWithResponse([](const Request&, Response& res) {
      if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
      send_error(res, res.status, status_text(res.status));
      return httplib::Server::HandlerResponse::Handled;
    }));
    s.set_exception_handler([](const Request&, Response& res, std::exception_ptr) {
      send_error(res, 500, "internal error");
    });

    // No Expect: 100-continue handler: httplib 0.11 answers a refused expectation but keeps the
    // connection, so the client's body would be parsed as requests. The default (100) lets the
    // body come, and the upload handlers refuse it (draining a modest excess).
    s.Get("/api/v1/health", [](const Request&, Response& res) { send_json(res, 200, {{"status", "ok"}}); });
    s.Get("/api/v1/info", [this](const Request&, Response& res) { info(res); });
    s.Get("/metrics", [this](const Request&, Response& res) { metrics(res); });

    s.Post("/api/v1/jobs", [this](const Request& req, Response& res, const httplib::ContentReader& read) {
      create(req, res, read, JobState::queued);
    });
    s.Post("/api/v1/jobs/init", [this](const Request& req, Response& res, const httplib::ContentReader& read) {
      create(req, res, read, JobState::uploading);
    });
    s.Get("/api/v1/jobs", [this](const Request& req, Response& res) { list(req, res); });
    s.Get(kJobPath, [this](const Request& req, Response& res) { with_job(req, res, [&](const Job& j) {
      send_json(res, 200, to_json(j, unix_now()));
    }); });
    s.Put(std::string(kJobPath) + "/files/([^/]+)",
          [this](const Request& req, Response& res, const httplib::ContentReader& read) { put_file(req, res, read); });
    s.Get(std::string(kJobPath) + "/files", [this](const Request& req, Response& res) {
      with_job(req, res, [&](const Job& j) { send_json(res, 200, {{"files", to_json(j.request)["files"]}}); });
    });
    s.Post(std::string(kJobPath) + "/commit", [this](const Request& req, Response& res) { commit(req, res); });
    s.Get(std::string(kJobPath) + "/log", [this](const Request& req, Response& res) { log(req, res); });
    s.Post(std::string(kJobPath) + "/cancel", [this](const Request& req, Response& res) { cancel(req, res); });
    s.Post(std::string(kJobPath) + "/restart", [this](const Request& req, Response& res) { restart(req, res); });
    s.Delete(kJobPath, [this](const Request& req, Response& res) { remove(req, res); });
    s.Get(std::string(kJobPath) + "/assets", [this](const Request& req, Response& res) { assets(req, res); });
    s.Get(std::string(kJobPath) + "/assets/([^/]+)", [this](const Request& req, Response& res) { asset(req, res); });

    const std::string& web = c_.options.web_dir;
    std::error_code ec;
    if (web.empty() || !fs::is_regular_file(web + "/index.html", ec) || !s.set_mount_point("/", web)) {
      s.Get("/", [](const Request&, Response& res) {
        res.set_content("<!doctype html><title>livgo</title><p>The web UI is not built (run <code>make</code>); "
                        "the API is at <code>/api/v1</code>.</p>",
                        "text/html");
      });
    }
  }

 private:
  httplib::Server::HandlerResponse authorize(const Request& req, Response& res) {
    // A request with neither Content-Length nor Transfer-Encoding has no body (RFC 9112 6.3),
    // but httplib 0.11 reads a POST/PUT/DELETE body until the client closes: `curl -X POST URL`
    // would hang. Saying so explicitly makes httplib read nothing.
    if (!req.has_header("Content-Length") && !req.has_header("Transfer-Encoding")) {
      const_cast<Request&>(req).set_header("Content-Length", "0");
    }
    const bool protected_path = req.path.rfind("/api/", 0) == 0 || req.path == "/metrics";
    if (c_.options.token.empty() || !protected_path) return httplib::Server::HandlerResponse::Unhandled;
    std::string presented;
    const std::string header = req.get_header_value("Authorization");
    if (header.rfind("Bearer ", 0) == 0) presented = header.substr(7);
    else if (req.has_param("token")) presented = req.get_param_value("token");
    if (!presented.empty() && constant_time_equal(presented, c_.options.token)) {
      return httplib::Server::HandlerResponse::Unhandled;
    }
    res.set_header("WWW-Authenticate", "Bearer");
    send_error_closing(res, 401, presented.empty() ? "authentication required (Authorization: Bearer TOKEN)"
                                                   : "invalid token");
    return httplib::Server::HandlerResponse::Handled;
  }

  template <class F>
  void with_job(const Request& req, Response& res, F&& f) {
    const auto job = c_.store.get(req.matches[1]);
    if (!job) return send_error(res, 404, "no job " + std::string(req.matches[1]));
    f(*job);
  }

  void info(Response& res) {
    send_json(res, 200,
              {{"version", c_.options.version},
               {"queue_length", c_.store.queue_length()},
               {"workers", c_.pool.workers()},
               {"running", c_.pool.running()},
               {"max_upload_bytes", c_.options.max_upload_bytes},
               {"retention_hours", c_.options.retention_hours},
               {"auth_required", !c_.options.token.empty()},
               {"presets", c_.presets.names()}});
  }

  void metrics(Response& res) {
    std::string out;
    auto family = [&](const char* name, const char* type, const char* help) {
      out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n";
    };
    auto sample = [&](const std::string& name_and_labels, const std::string& value) {
      out += name_and_labels + " " + value + "\n";
    };
    family("livgo_jobs", "gauge", "Jobs in the store by state.");
    for (const auto& [state, n] : c_.store.counts()) {
      sample("livgo_jobs{state=\"" + std::string(state_name(state)) + "\"}", std::to_string(n));
    }
    family("livgo_workers", "gauge", "Worker threads.");
    sample("livgo_workers", std::to_string(c_.pool.workers()));
    family("livgo_workers_busy", "gauge", "Workers running a job.");
    sample("livgo_workers_busy", std::to_string(c_.pool.running()));
    const auto& stats = c_.pool.stats();
    family("livgo_job_processing_seconds_total", "counter", "Wall time of finished job runs.");
    sample("livgo_job_processing_seconds_total", std::to_string(stats.processing_seconds.load()));
    family("livgo_job_runs_total", "counter", "Finished job runs by outcome.");
    sample("livgo_job_runs_total{outcome=\"completed\"}", std::to_string(stats.runs_completed.load()));
    sample("livgo_job_runs_total{outcome=\"failed\"}", std::to_string(stats.runs_failed.load()));
    sample("livgo_job_runs_total{outcome=\"canceled\"}", std::to_string(stats.runs_canceled.load()));
    family("livgo_upload_bytes_total", "counter", "Bytes of uploaded files received.");
    sample("livgo_upload_bytes_total", std::to_string(c_.metrics.upload_bytes.load()));
    family("livgo_http_responses_total", "counter", "HTTP responses by status code.");
    {
      std::lock_guard lock(c_.metrics.mutex);
      for (const auto& [code, n] : c_.metrics.responses_by_status) {
        sample("livgo_http_responses_total{code=\"" + std::to_string(code) + "\"}", std::to_string(n));
      }
    }
    res.set_content(out, "text/plain; version=0.0.4");
  }

  // POST /jobs (files and all, queued at once) and POST /jobs/init (fields and config only;
  // files follow with PUT, then commit).
  void create(const Request& req, Response& res, const httplib::ContentReader& read, JobState initial) {
    if (!req.is_multipart_form_data()) {
      return send_error_closing(res, 415, "expected multipart/form-data (fields files, config, preset, set, name)");
    }
    const auto limit = c_.options.max_upload_bytes;
    const unsigned long long declared = req.get_header_value<uint64_t>("Content-Length");
    if (declared > limit + kMultipartSlack) {
      return refuse_upload(read, true, declared - limit, res, 413,
                           "upload larger than the limit of " + std::to_string(limit) + " bytes");
    }
    const std::string staging = c_.options.data_dir + "/incoming/" + random_hex(16);
    std::error_code ec;
    fs::create_directories(staging + "/inputs", ec);
    if (ec) return send_error_closing(res, 500, "cannot store the upload");
    MultipartUpload upload(staging + "/inputs", staging + "/config.yaml", limit, initial == JobState::queued);
    const bool read_ok = read([&](const httplib::MultipartFormData& part) { return upload.on_part(part); },
                              [&](const char* data, size_t n) { return upload.on_data(data, n); });
    const bool stored = upload.finish();
    c_.metrics.upload_bytes += upload.bytes;
    auto discard = [&](int status, const std::string& message) {
      fs::remove_all(staging, ec);
      send_error_closing(res, status, message);
    };
    if (!stored) return discard(upload.status, upload.error);
    if (!read_ok) return discard(400, "the upload was interrupted or malformed");
    if (initial == JobState::queued && upload.files.empty()) {
      return discard(400, "no files: upload the bag (and RINEX/UBX files) as repeated 'files' fields");
    }
    JobRequest request;
    request.files = upload.files;
    request.has_config = upload.has_config;
    request.preset = upload.field("preset");
    if (!request.preset.empty()) {
      const auto preset = c_.presets.find(request.preset);
      if (!preset) return discard(400, "unknown preset '" + request.preset + "'");
      if (!preset->partial && request.has_config) {
        return discard(400, "preset '" + request.preset + "' is a whole configuration: give it or a config file, not both");
      }
    }
    for (const auto& s : upload.fields["set"]) {
      std::stringstream lines(s);  // one field may carry several lines
      for (std::string line; std::getline(lines, line);) {
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
        if (line.empty()) continue;
        if (line.find('=') == std::string::npos || line.front() == '=') {
          return discard(400, "set '" + line + "': expected section.key=value");
        }
        request.overrides.push_back(line);
      }
    }
    std::string name = upload.field("name");
    if (name.empty()) name = upload.files.empty() ? "job" : upload.files.front().name;
    const Job job = c_.store.create(name, request, initial, unix_now());
    const JobPaths paths(c_.options.data_dir, job.id);
    fs::rename(staging, paths.dir, ec);  // DATA/jobs exists since the service started
    if (ec) {
      c_.store.remove(job.id);
      return discard(500, "cannot store the upload");
    }
    if (initial == JobState::queued) c_.pool.notify();
    res.set_header("Location", "/api/v1/jobs/" + job.id);
    send_json(res, 201, {{"id", job.id}});
  }

  // PUT /jobs/ID/files/NAME?offset=N: raw bytes appended at N (the size already received, which
  // GET .../files tells); an interrupted part keeps what arrived, so the client resumes there.
  void put_file(const Request& req, Response& res, const httplib::ContentReader& read) {
    const unsigned long long declared = req.get_header_value<uint64_t>("Content-Length");
    const auto refuse = [&](int status, const std::string& message) {
      refuse_upload(read, false, declared, res, status, message);
    };
    const auto job = c_.store.get(req.matches[1]);
    if (!job) return refuse(404, "no job " + std::string(req.matches[1]));
    if (job->state != JobState::uploading) {
      return refuse(409, "job " + job->id + " is " + std::string(state_name(job->state)) +
                                              ": files can only be added before commit");
    }
    const auto name = sanitize_file_name(req.matches[2]);
    if (!name) {
      return refuse(400, "file name '" + std::string(req.matches[2]) +
                                              "' refused: use 1-128 letters, digits, '.', '-', '_' or '+'");
    }
    std::vector<InputFile> files = job->request.files;
    auto it = std::find_if(files.begin(), files.end(), [&](const InputFile& f) { return f.name == *name; });
    if (it == files.end()) it = files.insert(files.end(), InputFile{*name, 0});
    unsigned long long offset = 0;
    if (req.has_param("offset")) {
      const std::string text = req.get_param_value("offset");
      char* end = nullptr;
      offset = std::strtoull(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || text[0] == '-') return refuse(400, "offset: expected a byte count");
    }
    const JobPaths paths(c_.options.data_dir, job->id);
    const std::string path = paths.inputs + "/" + *name;
    std::error_code ec;
    const unsigned long long on_disk = fs::exists(path, ec) ? fs::file_size(path, ec) : 0;
    if (offset != on_disk) {
      return refuse(409, "offset " + std::to_string(offset) + " but " + std::to_string(on_disk) +
                                              " bytes of " + *name + " are stored: resume at that offset");
    }
    unsigned long long total = 0;
    for (const auto& f : files) total += f.name == *name ? 0 : f.size;
    const auto limit = c_.options.max_upload_bytes;
    if (total + offset + declared > limit) {
      return refuse_upload(read, false, total + offset + declared - limit, res, 413,
                           "upload larger than the limit of " + std::to_string(limit) + " bytes");
    }
    std::ofstream out(path, std::ios::binary | std::ios::app);
    unsigned long long received = 0;
    bool over = false, write_failed = false;
    read([&](const char* data, size_t n) {
      if (total + offset + received + n > limit) return !(over = true);
      out.write(data, static_cast<std::streamsize>(n));
      if (!out) return !(write_failed = true);
      received += n;
      return true;
    });
    out.close();
    c_.metrics.upload_bytes += received;
    if (over || write_failed) {
      fs::resize_file(path, offset, ec);  // what this request added is dropped
      if (offset == 0) fs::remove(path, ec);
      return send_error_closing(res, over ? 413 : 507,
                                over ? "upload larger than the limit of " + std::to_string(limit) + " bytes"
                                     : "cannot store the upload (disk full?)");
    }
    it->size = offset + received;
    c_.store.set_files(job->id, files);
    send_json(res, 200, {{"name", *name}, {"size", it->size}});
  }

  void commit(const Request& req, Response& res) {
    with_job(req, res, [&](const Job& job) {
      if (job.state != JobState::uploading) {
        return send_error(res, 409, "job " + job.id + " is " + std::string(state_name(job.state)) + ", not uploading");
      }
      if (job.request.files.empty()) return send_error(res, 400, "no files uploaded");
      c_.store.requeue(job.id);
      c_.pool.notify();
      send_json(res, 200, to_json(*c_.store.get(job.id), unix_now()));
    });
  }

  void list(const Request& req, Response& res) {
    const std::string state = req.get_param_value("status");
    nlohmann::json jobs = nlohmann::json::array();
    const double now = unix_now();
    for (const auto& j : c_.store.list()) {
      if (!state.empty() && state_name(j.state) != state) continue;
      jobs.push_back(to_json(j, now));
    }
    send_json(res, 200, {{"jobs", jobs}});
  }

  void log(const Request& req, Response& res) {
    with_job(req, res, [&](const Job& job) {
      size_t since = 0;
      try {
        if (req.has_param("since")) since = std::stoull(req.get_param_value("since"));
      } catch (const std::exception&) {
        return send_error(res, 400, "since: expected a line number");
      }
      const auto slice = read_log_lines(JobPaths(c_.options.data_dir, job.id).log, since, 1000);
      send_json(res, 200, {{"lines", slice.lines}, {"next", slice.next}});
    });
  }

  void cancel(const Request& req, Response& res) {
    with_job(req, res, [&](const Job& job) {
      if (is_finished(job.state)) {
        return send_error(res, 409, "job " + job.id + " is already " + std::string(state_name(job.state)));
      }
      if (!c_.pool.cancel(job.id)) {
        // Queued (or uploading): nothing runs; a worker that claims it meanwhile sees the token
        // too late, so cancel again after the claim.
        c_.store.finish(job.id, JobState::canceled, "", "", unix_now());
        if (c_.pool.cancel(job.id)) c_.pool.wait_stopped(job.id, 30.0);
      } else {
        c_.pool.wait_stopped(job.id, 30.0);
      }
      send_json(res, 200, to_json(*c_.store.get(job.id), unix_now()));
    });
  }

  void restart(const Request& req, Response& res) {
    with_job(req, res, [&](const Job& job) {
      if (!is_finished(job.state)) {
        return send_error(res, 409, "job " + job.id + " is " + std::string(state_name(job.state)) +
                                        ": only failed, canceled or completed jobs restart");
      }
      const JobPaths paths(c_.options.data_dir, job.id);
      std::error_code ec;
      fs::remove_all(paths.output, ec);
      fs::remove(paths.zip, ec);
      c_.store.requeue(job.id);
      c_.pool.notify();
      send_json(res, 200, to_json(*c_.store.get(job.id), unix_now()));
    });
  }

  void remove(const Request& req, Response& res) {
    with_job(req, res, [&](const Job& job) {
      if (!c_.remove_job(job.id)) return send_error(res, 409, "job " + job.id + " did not stop in time; try again");
      send_json(res, 200, {{"id", job.id}, {"deleted", true}});
    });
  }

  void assets(const Request& req, Response& res) {
    with_job(req, res, [&](const Job& job) {
      nlohmann::json list = nlohmann::json::array();
      for (const auto& a : list_assets(JobPaths(c_.options.data_dir, job.id))) {
        list.push_back({{"name", a.name}, {"size", a.size}, {"type", a.type}});
      }
      send_json(res, 200, {{"assets", list}});
    });
  }

  void asset(const Request& req, Response& res) {
    with_job(req, res, [&](const Job& job) {
      const std::string name = req.matches[2];
      for (const auto& a : list_assets(JobPaths(c_.options.data_dir, job.id))) {
        if (a.name != name) continue;
        auto file = std::make_shared<std::ifstream>(a.path, std::ios::binary);
        if (!*file) return send_error(res, 404, "asset " + name + " is gone");
        res.set_header("Content-Disposition", "attachment; filename=\"" + name + "\"");
        res.set_header("Accept-Ranges", "bytes");
        // httplib applies Range headers to a provider with a known length (206, Content-Range).
        res.set_content_provider(a.size, a.type, [file](size_t offset, size_t length, httplib::DataSink& sink) {
          std::vector<char> buf(std::min<size_t>(length, 1 << 16));
          file->clear();
          file->seekg(static_cast<std::streamoff>(offset));
          file->read(buf.data(), static_cast<std::streamsize>(buf.size()));
          const auto got = static_cast<size_t>(file->gcount());
          if (got == 0) return false;
          return sink.write(buf.data(), got);
        });
        return;
      }
      send_error(res, 404, "job " + job.id + " has no asset '" + name + "'");
    });
  }

  ApiContext& c_;
};

}  // namespace

void install_routes(httplib::Server& server, ApiContext& context) {
  auto routes = std::make_shared<Routes>(context);
  routes->install(server);
  context.routes = routes;  // the handlers refer to it
}

}  // namespace livgo::server
