#pragma once
// For core/rtklib sources only: includes rtklib.h (with Debian's flags, set by the build) and
// the shared lock. Include it last, after every other header, because rtklib.h defines the
// macros lock/unlock that would break <mutex> and friends.
#include <mutex>

#include "core/rtklib/rtklib_adapter.hpp"

#include <rtklib.h>  // NOLINT(llvm-include-order): must come last
#undef lock
#undef unlock

namespace livgo::rtk {

// RTKLIB has global state (trace, selected ephemerides, static buffers): one lock for all calls.
std::mutex& rtklib_mutex();

struct Navigation::Impl {
  nav_t nav{};
  ~Impl();
};

gtime_t to_rtklib(Time t);
Time from_rtklib(gtime_t g);

}  // namespace livgo::rtk
