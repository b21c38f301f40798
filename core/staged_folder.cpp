#include "core/staged_folder.hpp"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "core/error.hpp"

namespace livgo {

namespace fs = std::filesystem;

StagedFolder::StagedFolder(const std::string& final_path, bool replace_existing)
    : final_(final_path), replace_existing_(replace_existing) {
  if (final_.empty()) throw Error("output folder: empty path");
  while (final_.size() > 1 && final_.back() == '/') final_.pop_back();
  std::error_code ec;
  if (fs::exists(final_, ec)) {
    if (!fs::is_directory(final_, ec)) throw Error(final_ + ": exists and is not a folder");
    if (!replace_existing_ && !fs::is_empty(final_, ec))
      throw Error(final_ + ": folder exists and is not empty");
  }
  const fs::path target(final_);
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw Error(parent.string() + ": cannot create folder: " + ec.message());
  staging_ = (parent / ("." + target.filename().string() + ".partial-" + std::to_string(getpid())))
                 .string();
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec)
    throw Error(final_ + ": cannot create output folder: " +
                (ec ? ec.message() : std::string("unknown error")));
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedFolder::commit() {
  std::error_code ec;
  if (fs::exists(final_, ec)) {
    // Move the old result aside first so a failed rename never loses both.
    const std::string old = staging_ + ".old";
    fs::rename(final_, old, ec);
    if (ec) throw Error(final_ + ": cannot replace the existing folder: " + ec.message());
    fs::rename(staging_, final_, ec);
    if (ec) {
      fs::rename(old, final_);
      throw Error(final_ + ": cannot move results into place: " + ec.message());
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(staging_, final_, ec);
    if (ec) throw Error(final_ + ": cannot move results into place: " + ec.message());
  }
  committed_ = true;
}

}  // namespace livgo
