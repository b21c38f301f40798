#include "core/staged_folder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"

namespace livgo {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("livgo_staged_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(StagedFolder, AppearsOnlyOnCommit) {
  const fs::path dir = fresh_dir("commit");
  const std::string out = (dir / "run").string();
  {
    StagedFolder folder(out, false);
    std::ofstream(folder.file("a.txt")) << "x";
    EXPECT_FALSE(fs::exists(out));
    folder.commit();
  }
  EXPECT_TRUE(fs::exists(dir / "run" / "a.txt"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(StagedFolder, UncommittedLeavesNothing) {
  const fs::path dir = fresh_dir("abort");
  {
    StagedFolder folder((dir / "run").string(), false);
    std::ofstream(folder.file("a.txt")) << "x";
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(StagedFolder, ReplacesOrRefusesExisting) {
  const fs::path dir = fresh_dir("replace");
  fs::create_directories(dir / "run");
  std::ofstream(dir / "run" / "old.txt") << "old";
  EXPECT_THROW(StagedFolder((dir / "run").string(), false), Error);
  {
    StagedFolder folder((dir / "run").string(), true);
    std::ofstream(folder.file("new.txt")) << "new";
    folder.commit();
  }
  EXPECT_TRUE(fs::exists(dir / "run" / "new.txt"));
  EXPECT_FALSE(fs::exists(dir / "run" / "old.txt"));
}

TEST(StagedFolder, UnwritableParentIsNamed) {
  try {
    StagedFolder folder("/proc/livgo_cannot/run", false);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/livgo_cannot"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace livgo
