#pragma once
// A check of a serialized ROS1 message against its definition before ROS deserialises it.
//
// roscpp's deserialisers size every array from its 32-bit length field before reading the
// elements: a corrupt record whose length says 100 million points allocates gigabytes before the
// read runs past the end and throws. This walks the bytes with the layout the message's own
// definition gives (the full text a bag stores per connection, dependencies included) and
// refuses any length that the remaining bytes cannot hold, so deserialising afterwards allocates
// at most a small multiple of the record's size. No ROS headers: pure bytes and text.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace livgo::ingest {

class RosWireLayout {
 public:
  // `type` is "package/Name", `definition` the connection's message_definition text.
  // nullopt (with the reason in *error) when the text cannot be parsed or names a type it does
  // not define.
  static std::optional<RosWireLayout> parse(const std::string& type,
                                            const std::string& definition,
                                            std::string* error = nullptr);

  // nullopt when `size` bytes are exactly one message of this layout, otherwise what is wrong,
  // e.g. "field points: 400000000 elements of 19 bytes at byte 41, 1222 bytes left".
  std::optional<std::string> check(const std::uint8_t* data, std::size_t size) const;

  ~RosWireLayout();
  RosWireLayout(RosWireLayout&&) noexcept;
  RosWireLayout& operator=(RosWireLayout&&) noexcept;

 private:
  struct Impl;
  explicit RosWireLayout(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace livgo::ingest
