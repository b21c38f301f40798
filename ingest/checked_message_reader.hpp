#pragma once
// ROS bag messages deserialised only after their bytes pass the wire check against the bag's
// own definition of their type (ros_wire_check.hpp), so a corrupt length field costs a counted
// drop instead of a multi-gigabyte allocation. Used by every reader of bag messages (the bag
// source, `livgo inspect`). Not thread-safe: one per reader, like rosbag itself.
#include <ros/serialization.h>
#include <rosbag/message_instance.h>

#include <boost/make_shared.hpp>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ingest/ros_conversions.hpp"
#include "ingest/ros_wire_check.hpp"

namespace livgo::ingest {

// The reason ConversionNotes::rejected carries for bytes that do not deserialise.
inline constexpr const char* kCorruptMessage = "corrupt bag data (does not deserialize)";

class CheckedMessageReader {
 public:
  explicit CheckedMessageReader(std::string bag_path) : path_(std::move(bag_path)) {}

  // The message, or null with notes.rejected set (md5sum of another type, corrupt bytes; the
  // particulars of corrupt bytes in `detail`).
  template <class Message>
  boost::shared_ptr<Message> read(const rosbag::MessageInstance& m, ConversionNotes& notes,
                                  std::string& detail) {
    const std::string& md5 = m.getMD5Sum();
    if (md5 != "*" && md5 != ros::message_traits::md5sum<Message>()) {
      notes.rejected = "md5sum differs from the known type";
      return nullptr;
    }
    try {
      buffer_.resize(m.size());
      ros::serialization::OStream out(buffer_.data(), static_cast<std::uint32_t>(buffer_.size()));
      m.write(out);  // throws on a corrupt chunk
    } catch (const std::exception& e) {
      notes.rejected = kCorruptMessage;
      detail = e.what();
      return nullptr;
    }
    auto msg = boost::make_shared<Message>();
    if (auto why = deserialize_checked(layout_of(m), buffer_.data(), buffer_.size(), *msg)) {
      notes.rejected = kCorruptMessage;
      detail = *why;
      return nullptr;
    }
    return msg;
  }

  template <class Message>
  boost::shared_ptr<Message> read(const rosbag::MessageInstance& m) {
    ConversionNotes notes;
    std::string detail;
    return read<Message>(m, notes, detail);
  }

 private:
  // Null when the bag's definition cannot be parsed (said once in the log; such messages are
  // then deserialised unchecked, as roscpp would).
  const RosWireLayout* layout_of(const rosbag::MessageInstance& m);

  std::string path_;
  std::map<std::string, std::optional<RosWireLayout>> layouts_;  // by message type
  std::vector<std::uint8_t> buffer_;                             // one message, reused
};

}  // namespace livgo::ingest
