#include "core/progress.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace livgo {
namespace {

TEST(Progress, StagesMapIntoTheirSpanAndNeverGoBack) {
  std::vector<double> seen;
  std::vector<std::string> stages;
  Progress progress([&](double f, std::string_view stage) {
    seen.push_back(f);
    stages.emplace_back(stage);
  });
  progress.begin_stage("read", 0.0, 0.2);
  progress.report(0.5);
  EXPECT_DOUBLE_EQ(progress.fraction(), 0.1);
  progress.report(0.25);  // backwards: ignored
  EXPECT_DOUBLE_EQ(progress.fraction(), 0.1);
  progress.begin_stage("estimate", 0.2, 0.9);
  progress.report(2.0);  // clamped
  EXPECT_DOUBLE_EQ(progress.fraction(), 0.9);
  progress.finish();
  EXPECT_DOUBLE_EQ(progress.fraction(), 1.0);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1]);
  EXPECT_EQ(stages.back(), "estimate");
}

TEST(CancelToken, ThrowsOnceCancelled) {
  CancelToken token;
  EXPECT_NO_THROW(token.throw_if_cancelled());
  token.cancel();
  EXPECT_TRUE(token.cancelled());
  EXPECT_THROW(token.throw_if_cancelled(), Cancelled);
}

}  // namespace
}  // namespace livgo
