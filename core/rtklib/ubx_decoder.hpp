#pragma once
// u-blox binary logs (UBX RXM-RAWX observations, RXM-SFRBX navigation subframes) decoded by
// RTKLIB's UBX decoder, message by message from a file: raw measurements as GnssEpoch,
// broadcast ephemerides and ionosphere parameters as plain values.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/gnss.hpp"
#include "core/rtklib/ephemeris.hpp"

namespace livgo::rtk {

struct UbxItem {
  enum class Kind { epoch, ephemeris, glonass_ephemeris, iono };
  Kind kind = Kind::epoch;
  GnssEpoch epoch;
  KeplerEphemeris ephemeris;
  GlonassEphemeris glonass_ephemeris;
  KlobucharParameters iono;
};

class UbxDecoder {
 public:
  // Throws InputError naming the file when it cannot be opened.
  explicit UbxDecoder(const std::string& path);
  ~UbxDecoder();
  UbxDecoder(const UbxDecoder&) = delete;
  UbxDecoder& operator=(const UbxDecoder&) = delete;

  // The next decoded item; nullopt at the end of the file.
  std::optional<UbxItem> next();
  // Messages RTKLIB rejected (bad checksum, bad length, undecodable subframes).
  std::uint64_t errors() const { return errors_; }
  std::uint64_t offset() const;  // bytes consumed so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t errors_ = 0;
};

}  // namespace livgo::rtk
