// u-blox logs through RTKLIB's UBX decoder and UbxSource: any bytes give epochs, ephemerides
// or counted errors, nothing else.
#include <unistd.h>

#include <cstdint>
#include <cstdio>

#include "core/error.hpp"
#include "ingest/ubx_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  char path[] = "/tmp/livgo_fuzz_ingest_ubx_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return 0;
  FILE* f = fdopen(fd, "wb");
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    livgo::ingest::UbxSource source(path);
    while (source.next()) {
    }
  } catch (const livgo::Error&) {
  }
  unlink(path);
  return 0;
}
