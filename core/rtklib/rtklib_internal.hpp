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

// Satellite numbering, shared by every adapter source. RTKLIB numbers SBAS and QZSS by PRN
// (120-158, 193-202); SatelliteId keeps the RINEX number (S20, J01).
int rtklib_system(GnssSystem system);
// nullopt for systems livgo has no name for (SYS_NONE, LEO).
std::optional<SatelliteId> satellite_from_rtklib(int sys, int rtklib_prn);
// Caller holds rtklib_mutex(). 0 when RTKLIB has no number for the satellite.
int satellite_number_locked(SatelliteId id);
std::optional<SatelliteId> satellite_id_locked(int number);

gtime_t to_rtklib(Time t);
Time from_rtklib(gtime_t g);

}  // namespace livgo::rtk
