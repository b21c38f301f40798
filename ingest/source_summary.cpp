#include "ingest/source_summary.hpp"

namespace livgo::ingest {

namespace {

std::string reasons(const std::map<std::string, std::size_t>& counts) {
  std::string out;
  for (const auto& [reason, n] : counts) {
    out += (out.empty() ? "" : ", ") + reason + " " + std::to_string(n);
  }
  return out;
}

std::size_t sum(const std::map<std::string, std::size_t>& counts) {
  std::size_t n = 0;
  for (const auto& entry : counts) n += entry.second;
  return n;
}

}  // namespace

std::size_t SourceSummary::total_read() const {
  std::size_t n = 0;
  for (const auto& entry : topics) n += entry.second.read;
  return n;
}

std::size_t SourceSummary::total_delivered() const {
  std::size_t n = 0;
  for (const auto& entry : topics) n += entry.second.delivered;
  return n;
}

std::size_t SourceSummary::total_dropped() const {
  std::size_t n = 0;
  for (const auto& entry : topics) n += sum(entry.second.dropped);
  return n;
}

std::vector<std::string> SourceSummary::describe() const {
  std::vector<std::string> lines;
  for (const auto& [name, t] : topics) {
    std::string line = name + ": read " + std::to_string(t.read) + ", delivered " +
                       std::to_string(t.delivered) + ", dropped " + std::to_string(sum(t.dropped));
    if (!t.dropped.empty()) line += " (" + reasons(t.dropped) + ")";
    if (!t.removed.empty()) line += "; parts removed: " + reasons(t.removed);
    lines.push_back(line);
  }
  for (const auto& e : errors) lines.push_back("error: " + e);
  return lines;
}

}  // namespace livgo::ingest
