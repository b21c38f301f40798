// RINEX through the ingest sources (format detection, RTKLIB reading, the malformed-line scan,
// inspect's statistics): any file content gives messages or an InputError, nothing else.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "core/error.hpp"
#include "ingest/inspect.hpp"
#include "ingest/rinex_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  char path[] = "/tmp/livgo_fuzz_ingest_rinex_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return 0;
  FILE* f = fdopen(fd, "wb");
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    livgo::ingest::RinexObsSource obs(path);
    while (obs.next()) {
    }
  } catch (const livgo::Error&) {
  }
  try {
    livgo::ingest::RinexNavSource nav({path});
    while (nav.next()) {
    }
  } catch (const livgo::Error&) {
  }
  // inspect only on what it reads as RINEX: bags and UBX have targets of their own.
  if (livgo::ingest::detect_format(path).rfind("rinex", 0) == 0) {
    try {
      (void)livgo::ingest::inspect_file(path, {});
    } catch (const livgo::Error&) {
    }
  }
  unlink(path);
  return 0;
}
