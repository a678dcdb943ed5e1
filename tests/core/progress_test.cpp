#include "forestinv/core/progress.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace forestinv {
namespace {

TEST(ProgressTest, LineShowsCountRateAndEta) {
  EXPECT_EQ(Progress::FormatLine("odometry", 50, 200, "scans", 5.0),
            "odometry: 50/200 scans  10.0 scans/s  ETA 0:15");
  EXPECT_EQ(Progress::FormatLine("odometry", 200, 200, "scans", 20.0),
            "odometry: 200/200 scans  10.0 scans/s  in 0:20");
  EXPECT_EQ(Progress::FormatLine("read", 7, 0, "msgs", 1.0), "read: 7 msgs  7.0 msgs/s");
  EXPECT_EQ(Progress::FormatLine("long", 1, 10000, "scans", 1.0),
            "long: 1/10000 scans  1.0 scans/s  ETA 2:46:39");
}

TEST(ProgressTest, CountsFromSeveralThreads) {
  Progress p("t", 1000, "items", 1e9);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 250; ++i) p.Advance();
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(p.done(), 1000u);
}

}  // namespace
}  // namespace forestinv
