#pragma once
// The one door to RTKLIB 2.4.3 b34 (Debian librtklib1). Nothing outside core/rtklib includes
// rtklib.h: this header speaks core types only. RTKLIB keeps global state and is not
// thread-safe, so every call into it here holds one process-wide mutex.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/gnss.hpp"
#include "core/time.hpp"

namespace livgo::rtk {

// The struct sizes that prove rtklib.h was compiled with Debian's flags.
struct StructSizes {
  std::size_t obsd_t = 0;
  std::size_t prcopt_t = 0;
  int maxsat = 0;
};
StructSizes struct_sizes();
std::string library_version();  // "2.4.3 b34"

// RTKLIB's gtime_t (seconds since 1970-01-01 in the GPS time scale + fraction), without the
// header: same fields, same meaning.
struct GTime {
  std::int64_t time = 0;
  double sec = 0.0;  // [0, 1)
};
GTime to_gtime(Time t);
Time from_gtime(GTime g);

// RTKLIB satellite numbers (1..MAXSAT); 0 when the satellite is outside RTKLIB's tables.
int satellite_number(SatelliteId id);
std::optional<SatelliteId> satellite_id(int number);

// Broadcast ephemerides and ionosphere/UTC parameters (RTKLIB nav_t, kept on the heap: it is
// about 650 kB).
class Navigation {
 public:
  Navigation();
  ~Navigation();
  Navigation(Navigation&&) noexcept;
  Navigation& operator=(Navigation&&) noexcept;

  std::size_t num_ephemerides() const;          // GPS, Galileo, BeiDou, QZSS, IRNSS
  std::size_t num_glonass_ephemerides() const;
  // GLONASS frequency channel of a satellite, if an ephemeris gave it.
  std::optional<int> glonass_channel(int prn) const;

  struct Impl;
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

struct StationInfo {
  std::string marker_name;
  std::string receiver_type;
  std::string antenna_type;
  Eigen::Vector3d approx_position_ecef = Eigen::Vector3d::Zero();  // header, m; zero if absent
  Eigen::Vector3d antenna_delta = Eigen::Vector3d::Zero();  // east, north, up (RTKLIB sta_t.del)
};

struct ObservationFile {
  StationInfo station;
  std::vector<GnssEpoch> epochs;  // time-ordered
};

// Reads a whole RINEX 2.10-3.04 observation file. GLONASS carrier frequencies are filled when
// `nav` knows the satellites' channels, other systems' always. Throws InputError naming the
// file when it cannot be read or holds no observation epochs.
ObservationFile read_rinex_obs(const std::string& path, const Navigation* nav = nullptr);

// Reads RINEX navigation files (several at once, mixed or per system) into one Navigation.
Navigation read_rinex_nav(const std::vector<std::string>& paths);

}  // namespace livgo::rtk
