#pragma once
// Locating the shared real recordings (../shared/data). Tests that need them call
// LIVGO_REQUIRE_SHARED_DATA("gnss/...") which skips with a message when the file is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace livgo::test {

inline std::string shared_data(const std::string& relative) {
  return std::string(LIVGO_SHARED_DATA_DIR) + "/" + relative;
}

}  // namespace livgo::test

#define LIVGO_REQUIRE_SHARED_DATA(relative)                                                  \
  do {                                                                                       \
    if (!std::filesystem::exists(::livgo::test::shared_data(relative))) {                    \
      GTEST_SKIP() << "shared data not found: " << ::livgo::test::shared_data(relative)      \
                   << " (the ../shared/data folder is absent on this machine)";              \
    }                                                                                        \
  } while (0)
