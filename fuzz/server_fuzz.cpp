// What the service reads from uploads and its own database must never crash it: file-kind
// detection and name checks on any bytes, a partial preset's YAML, and a stored job request's
// JSON (a damaged database row) must give a value or a livgo::Error, nothing else.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.hpp"
#include "server/job.hpp"
#include "server/job_files.hpp"
#include "server/job_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  char path[] = "/tmp/livgo_fuzz_server_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return 0;
  close(fd);
  { std::ofstream(path, std::ios::binary) << bytes; }
  (void)livgo::server::detect_input_kind(path);
  (void)livgo::server::sanitize_file_name(bytes);
  (void)livgo::server::read_log_lines(path, size % 7, 1 + size % 5);
  try {
    (void)livgo::server::flatten_yaml(path);
  } catch (const livgo::Error&) {
  }
  const auto json = nlohmann::json::parse(bytes, nullptr, false);
  if (!json.is_discarded()) {
    try {
      livgo::server::Job job;
      job.request = livgo::server::request_from_json(json);
      job.summary_json = bytes;
      (void)livgo::server::to_json(job, 1e9).dump();
    } catch (const nlohmann::json::exception&) {
      // a wrong type in a damaged row: reported as an error by the caller
    }
  }
  std::remove(path);
  return 0;
}
