// The real forestinv binary, as a user runs it: help, info on real files, and
// bad input giving one clear line and a non-zero exit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "forestinv/pipeline/stages.hpp"
#include "support/test_support.hpp"

namespace forestinv {
namespace {

using ::forestinv::testing::RunForestinv;
using ::forestinv::testing::ScratchDir;
using ::forestinv::testing::WriteFile;
using ::testing::HasSubstr;
using ::testing::Not;

std::string Quote(const std::string& s) { return "'" + s + "'"; }

// An error is one line, names the file, and exits non-zero.
void ExpectOneLineError(const testing::CommandResult& r, const std::string& path, const std::string& problem) {
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr(path));
  EXPECT_THAT(r.output, HasSubstr(problem));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(CliTest, HelpListsInfoAndExactlyTheRegisteredStages) {
  const auto r = RunForestinv("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("info"));
  const bool have_stages = !pipeline::Stages().empty();
  // `run` is offered only when it can do something.
  EXPECT_EQ(r.output.find("\n  run ") != std::string::npos, have_stages) << r.output;
  for (const auto& s : pipeline::Stages()) EXPECT_THAT(r.output, HasSubstr(std::string(s->Name())));
  EXPECT_EQ(RunForestinv("info --help").exit_code, 0);
  EXPECT_NE(RunForestinv("").exit_code, 0);  // a subcommand is required
  EXPECT_THAT(RunForestinv("--version").output, HasSubstr("forestinv 0."));
}

TEST(CliTest, InfoDescribesARealBag) {
  std::string bag;
  FORESTINV_REQUIRE_SHARED("rosbag/robot_localization_test1.bag", bag);
  const auto r = RunForestinv("info " + Quote(bag));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("/imu/data"));
  EXPECT_THAT(r.output, HasSubstr("sensor_msgs/Imu"));
  EXPECT_THAT(r.output, HasSubstr("11865"));
  EXPECT_THAT(r.output, HasSubstr("bz2"));
  EXPECT_THAT(r.output, HasSubstr("m/s2"));

  const auto j = RunForestinv("--quiet info --json " + Quote(bag));
  ASSERT_EQ(j.exit_code, 0) << j.output;
  const auto info = nlohmann::json::parse(j.output);
  EXPECT_EQ(info["imu_topic"], "/imu/data");
  EXPECT_EQ(info["gnss_topic"], "/fix");
  EXPECT_EQ(info["lidar_topic"], "");
  EXPECT_NEAR(info["duration_s"].get<double>(), 395, 5);
  for (const auto& t : info["topics"]) {
    if (t["name"] == "/imu/data") {
      EXPECT_NEAR(t["rate_hz"].get<double>(), 30, 1.5);
    }
  }
  EXPECT_NEAR(info["imu_gravity_norm"].get<double>(), 9.8, 0.3);
}

TEST(CliTest, InfoDescribesARealForestPlot) {
  std::string las;
  FORESTINV_REQUIRE_SHARED("forest/treels_pine_plot.las", las);
  const auto r = RunForestinv("--quiet info --json " + Quote(las));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto info = nlohmann::json::parse(r.output);
  EXPECT_GT(info["points"].get<int>(), 100000);
  EXPECT_NEAR(info["bounds_min"][2].get<double>(), 49, 1.5);
  EXPECT_NEAR(info["bounds_max"][2].get<double>(), 69, 1.5);
}

TEST(CliTest, MissingFileIsOneLineError) {
  ExpectOneLineError(RunForestinv("info /nonexistent/survey.bag"), "/nonexistent/survey.bag", "no such file");
}

TEST(CliTest, NotABagIsOneLineError) {
  ScratchDir dir;
  const std::string path = dir / "notes.bag";
  WriteFile(path, "these are field notes, not a bag\n");
  ExpectOneLineError(RunForestinv("info " + Quote(path)), path, "not a ROS1 bag");
}

TEST(CliTest, TruncatedBagSaysHowFarItRead) {
  std::string bag;
  FORESTINV_REQUIRE_SHARED("rosbag/robot_localization_test2.bag", bag);
  ScratchDir dir;
  const std::string path = dir / "cut.bag";
  std::filesystem::copy_file(bag, path);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  ExpectOneLineError(RunForestinv("info " + Quote(path)), path, "truncated");
}

TEST(CliTest, BadLasHeaderIsOneLineError) {
  ScratchDir dir;
  const std::string path = dir / "broken.las";
  WriteFile(path, std::string("LASF") + std::string(50, '\0'));
  const auto r = RunForestinv("info " + Quote(path));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr(path));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(CliTest, BadLogLevelIsRejected) {
  const auto r = RunForestinv("--log-level loud info /nonexistent.bag");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("loud"));
  EXPECT_THAT(r.output, Not(HasSubstr("nonexistent")));
}

}  // namespace
}  // namespace forestinv

namespace forestinv {
namespace {

TEST(CliSimulateTest, BadPresetAndBadKeyAreOneLineErrorsAndWriteNothing) {
  ScratchDir dir;
  const std::string out = dir / "sim";
  auto r = RunForestinv("simulate --preset paper-brich-25m --out " + Quote(out));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("paper-birch-25m"));  // the list of presets
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  r = RunForestinv("simulate --preset demo-small --set scene.tree_density=3 --out " + Quote(out));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("scene.tree_density: unknown key"));
  r = RunForestinv("simulate --preset demo-small --set scene.slope_deg=60 --out " + Quote(out));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("scene.slope_deg"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CliSimulateTest, PrintConfigListsEverySection) {
  const auto r = RunForestinv("simulate --preset paper-birch-25m --print-config");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["sensor"]["model"], "mid360");
  EXPECT_EQ(j["scene"]["plot_size_x_m"], 25);
  EXPECT_EQ(j["imu"]["accel_unit"], "g");
  EXPECT_TRUE(j.contains("platform"));
  EXPECT_TRUE(j.contains("run"));
}

TEST(CliTest, RunOnAMissingLogWritesNoWorkDirectory) {
  ScratchDir dir;
  ExpectOneLineError(RunForestinv("--quiet run /nonexistent/survey.bag --work " + Quote(dir / "w")),
                     "/nonexistent/survey.bag", "no such file or folder");
  EXPECT_FALSE(std::filesystem::exists(dir / "w"));
}

TEST(CliTest, SensorPresetSetsTheDriversKeysAndTheModel) {
  ScratchDir dir;
  const auto config_of = [&](const std::string& args) {
    const auto r = RunForestinv("--quiet run --work " + Quote(dir / "w") + " --print-config " + args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output);
  };
  const nlohmann::json mid360 = config_of("--sensor mid360");
  // configs/livox_mid360.json: livox_ros_driver2's topic, g units, the MID360 manual's IMU offset.
  EXPECT_EQ(mid360["input"]["lidar_topic"], "/livox/lidar");
  EXPECT_EQ(mid360["input"]["imu_accel_unit"], "g");
  EXPECT_DOUBLE_EQ(mid360["input"]["imu_from_lidar_xyz_qxyzw"][2].get<double>(), 0.04412);
  EXPECT_EQ(mid360["segment"]["sensor"], "mid360");
  EXPECT_EQ(config_of("--sensor vlp16")["input"]["lidar_topic"], "/velodyne_points");
  // Spinning LiDARs get the ring-aware plane gate; the MID360 keeps the default (0).
  EXPECT_EQ(config_of("--sensor vlp16")["odometry"]["plane_min_spread"], 0.1);
  EXPECT_EQ(config_of("--sensor os1-64")["odometry"]["plane_min_spread"], 0.1);
  EXPECT_EQ(mid360["odometry"]["plane_min_spread"], 0.0);
  // --config and --set still win over the preset.
  WriteFile(dir / "c.json", R"({"input": {"imu_accel_unit": "m/s2"}})");
  const nlohmann::json both =
      config_of("--sensor mid360 --config " + Quote(dir / "c.json") + " --set input.lidar_topic=/points");
  EXPECT_EQ(both["input"]["imu_accel_unit"], "m/s2");
  EXPECT_EQ(both["input"]["lidar_topic"], "/points");
  EXPECT_EQ(both["input"]["point_time"], "livox");
  const auto bad = RunForestinv("run --work " + Quote(dir / "w") + " --sensor hdl64");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.output, HasSubstr("--sensor hdl64: unknown sensor (known: mid360, vlp16, os1-64)"));
  EXPECT_FALSE(std::filesystem::exists(dir / "w"));
}

}  // namespace
}  // namespace forestinv
