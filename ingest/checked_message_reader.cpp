#include "ingest/checked_message_reader.hpp"

#include <spdlog/spdlog.h>

namespace livgo::ingest {

const RosWireLayout* CheckedMessageReader::layout_of(const rosbag::MessageInstance& m) {
  const std::string& type = m.getDataType();
  auto found = layouts_.find(type);
  if (found == layouts_.end()) {
    std::string error;
    found = layouts_.emplace(type, RosWireLayout::parse(type, m.getMessageDefinition(), &error))
                .first;
    if (!found->second) {
      spdlog::warn("{}: {}; its messages are read without the length check", path_, error);
    }
  }
  return found->second ? &*found->second : nullptr;
}

}  // namespace livgo::ingest
