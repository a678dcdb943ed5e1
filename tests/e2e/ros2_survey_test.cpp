// The same simulated survey written as a ROS 1 bag, an MCAP bag folder and a
// sqlite3 bag folder (`simulate --format bag|mcap|db3`) gives byte-identical
// odometry outputs through the real binary: the ROS 2 readers hand the stages
// exactly what the ROS 1 reader does. Only diagnostics.csv's time_ms column
// (wall-clock per scan) may differ.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "e2e_support.hpp"
#include "support/test_support.hpp"

namespace forestinv {
namespace {

using ::forestinv::e2e::Quote;
using ::forestinv::testing::ReadFile;
using ::forestinv::testing::RunForestinv;
using ::forestinv::testing::ScratchDir;
using ::testing::HasSubstr;

// diagnostics.csv without its time_ms column.
std::string WithoutTiming(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  int column = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream cs(line);
    for (std::string cell; std::getline(cs, cell, ',');) cells.push_back(cell);
    if (column < 0) column = int(std::find(cells.begin(), cells.end(), "time_ms") - cells.begin());
    if (column < int(cells.size())) cells.erase(cells.begin() + column);
    for (const auto& c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

TEST(Ros2SurveyTest, BagMcapAndDb3GiveIdenticalOdometry) {
  ScratchDir dir;
  std::map<std::string, std::string> logs = {
      {"bag", dir / "sim_bag/survey.bag"}, {"mcap", dir / "sim_mcap/survey"}, {"db3", dir / "sim_db3/survey"}};
  for (const auto& [format, log] : logs) {
    auto r = RunForestinv("--quiet simulate --preset demo-small --seed 6 --set platform.duration_s=3"
                          " --set scene.plot_size_x_m=10 --set scene.plot_size_y_m=10 --set scene.margin_m=2"
                          " --format " + format + " --out " + Quote(dir / ("sim_" + format)));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = RunForestinv("info " + Quote(log));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr(format == "bag" ? "ROS1 bag" : "ROS2 bag"));
    EXPECT_THAT(r.output, HasSubstr("point time:  livox"));
    r = RunForestinv("--quiet odometry " + Quote(log) + " --work " + Quote(dir / ("work_" + format)) +
                     " --set 'input.imu_from_lidar_xyz_qxyzw=[0,0,0.1,0,0,0,1]'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  for (const char* file : {"trajectory.tum", "keyframes.tum", "map.pcd"}) {
    const std::string bag = ReadFile(dir / "work_bag/odometry/" + std::string(file));
    ASSERT_GT(bag.size(), 100u) << file;
    EXPECT_TRUE(bag == ReadFile(dir / "work_mcap/odometry/" + std::string(file))) << file << " differs for mcap";
    EXPECT_TRUE(bag == ReadFile(dir / "work_db3/odometry/" + std::string(file))) << file << " differs for db3";
  }
  const std::string diagnostics = WithoutTiming(ReadFile(dir / "work_bag/odometry/diagnostics.csv"));
  EXPECT_EQ(diagnostics, WithoutTiming(ReadFile(dir / "work_mcap/odometry/diagnostics.csv")));
  EXPECT_EQ(diagnostics, WithoutTiming(ReadFile(dir / "work_db3/odometry/diagnostics.csv")));
}

}  // namespace
}  // namespace forestinv
