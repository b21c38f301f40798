// RINEX reading through the RTKLIB adapter: any file content gives epochs or an InputError.
// RTKLIB reads from a path, so the input goes through a temporary file.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "core/error.hpp"
#include "core/rtklib/rtklib_adapter.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  char path[] = "/tmp/livgo_fuzz_rinex_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return 0;
  FILE* f = fdopen(fd, "wb");
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const auto nav = livgo::rtk::read_rinex_nav({path});
    (void)livgo::rtk::read_rinex_obs(path, &nav);
  } catch (const livgo::Error&) {
  }
  try {
    (void)livgo::rtk::read_rinex_obs(path);
  } catch (const livgo::Error&) {
  }
  unlink(path);
  return 0;
}
