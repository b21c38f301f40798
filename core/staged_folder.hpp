#pragma once
// An output folder that appears only when complete: everything is written into a hidden
// sibling staging folder that commit() renames into place. An interrupted or failed run leaves
// no folder that looks finished (the staging folder is removed when the object dies
// uncommitted).
#include <string>

namespace livgo {

class StagedFolder {
 public:
  // Throws livgo::Error naming the folder when it cannot be created (unwritable parent, the
  // target exists and is not a folder, or exists and `replace_existing` is false).
  StagedFolder(const std::string& final_path, bool replace_existing);
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  // Where to write now.
  const std::string& path() const { return staging_; }
  std::string file(const std::string& name) const { return staging_ + "/" + name; }
  // Moves the finished folder into place (replacing an earlier result if allowed).
  void commit();

 private:
  std::string final_;
  std::string staging_;
  bool replace_existing_;
  bool committed_ = false;
};

}  // namespace livgo
