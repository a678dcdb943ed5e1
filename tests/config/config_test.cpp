#include "forestinv/config/config.hpp"

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::config {
namespace {

using ::testing::HasSubstr;

using ::forestinv::testing::ErrorOf;

TEST(ConfigTest, DefaultsRoundTripThroughJson) {
  const Config defaults;
  const nlohmann::json j = defaults.ToJson();
  EXPECT_EQ(j["input"]["max_imu_gap_s"], 0.5);
  EXPECT_EQ(j["general"]["threads"], 0);
  EXPECT_EQ(Config::FromJson(j).ToJson(), j);
}

TEST(ConfigTest, MissingKeysTakeDefaults) {
  const Config c = Config::FromJson({{"input", {{"min_range_m", 1.5}}}});
  EXPECT_DOUBLE_EQ(c.input.min_range_m, 1.5);
  EXPECT_DOUBLE_EQ(c.input.max_imu_gap_s, InputOptions().max_imu_gap_s);
}

TEST(ConfigTest, UnknownKeyAndSectionAreNamed) {
  EXPECT_EQ(ErrorOf([] { Config::FromJson({{"input", {{"min_rnge_m", 1}}}}); }),
            "input.min_rnge_m: unknown key");
  EXPECT_EQ(ErrorOf([] { Config::FromJson({{"clustr", nlohmann::json::object()}}); }),
            "clustr: unknown config section");
}

TEST(ConfigTest, WrongTypesAndFailedChecksAreNamed) {
  EXPECT_THAT(ErrorOf([] { Config::FromJson({{"general", {{"threads", 1.5}}}}); }),
              HasSubstr("general.threads: expected an integer"));
  EXPECT_THAT(ErrorOf([] { Config::FromJson({{"input", {{"max_imu_gap_s", "x"}}}}); }),
              HasSubstr("input.max_imu_gap_s: expected a number"));
  EXPECT_THAT(ErrorOf([] { Config::FromJson({{"input", {{"max_imu_gap_s", -1}}}}); }),
              HasSubstr("input.max_imu_gap_s: must be > 0"));
  EXPECT_THAT(ErrorOf([] { Config::FromJson({{"input", {{"point_time", "velo"}}}}); }),
              HasSubstr("input.point_time: must be one of"));
  EXPECT_THAT(
      ErrorOf([] { Config::FromJson({{"input", {{"imu_from_lidar_xyz_qxyzw", {0, 0, 0, 0, 0, 0, 2}}}}}); }),
      HasSubstr("unit norm"));
}

TEST(ConfigTest, SetOverridesParseValuesAndRejectTypos) {
  nlohmann::json j = nlohmann::json::object();
  ApplyOverride("input.min_range_m=2", &j);
  ApplyOverride("input.lidar_topic=/livox/lidar", &j);
  ApplyOverride("input.allow_truncated=true", &j);
  ApplyOverride("input.imu_from_lidar_xyz_qxyzw=[0.1,0,0,0,0,0,1]", &j);
  const Config c = Config::FromJson(j);
  EXPECT_DOUBLE_EQ(c.input.min_range_m, 2);
  EXPECT_EQ(c.input.lidar_topic, "/livox/lidar");
  EXPECT_TRUE(c.input.allow_truncated);
  EXPECT_DOUBLE_EQ(c.input.imu_from_lidar_xyz_qxyzw[0], 0.1);

  EXPECT_THAT(ErrorOf([&] { ApplyOverride("input.min_rnge_m=2", &j); }),
              HasSubstr("input.min_rnge_m: unknown key"));
  EXPECT_THAT(ErrorOf([&] { ApplyOverride("min_range_m=2", &j); }), HasSubstr("expected section.key=value"));
  EXPECT_THAT(ErrorOf([&] { ApplyOverride("input.min_range_m", &j); }), HasSubstr("expected section.key=value"));
}

TEST(ConfigTest, ResolvePrecedenceIsDefaultsThenFileThenSet) {
  ::forestinv::testing::ScratchDir dir;
  const std::string path = dir / "c.json";
  ::forestinv::testing::WriteFile(path, R"({ // comments are allowed
    "input": {"min_range_m": 1.0, "max_imu_gap_s": 0.2}})");
  const Config c = ResolveConfig(path, {"input.min_range_m=3"});
  EXPECT_DOUBLE_EQ(c.input.min_range_m, 3);
  EXPECT_DOUBLE_EQ(c.input.max_imu_gap_s, 0.2);
  EXPECT_DOUBLE_EQ(c.input.lidar_time_offset_s, 0.0);
}

TEST(ConfigTest, ResolveNamesTheFileOnErrors) {
  ::forestinv::testing::ScratchDir dir;
  const std::string bad_json = dir / "bad.json";
  ::forestinv::testing::WriteFile(bad_json, "{ nope");
  EXPECT_THAT(ErrorOf([&] { ResolveConfig(bad_json, {}); }), HasSubstr(bad_json + ": not valid JSON"));
  const std::string typo = dir / "typo.json";
  ::forestinv::testing::WriteFile(typo, R"({"input": {"lidar_topik": "/x"}})");
  EXPECT_THAT(ErrorOf([&] { ResolveConfig(typo, {}); }),
              HasSubstr(typo + ": input.lidar_topik: unknown key"));
  EXPECT_THAT(ErrorOf([&] { ResolveConfig(dir / "missing.json", {}); }), HasSubstr("cannot open"));
  EXPECT_THAT(ErrorOf([&] { ResolveConfig("", {"input.max_imu_gap_s=abc"}); }),
              HasSubstr("input.max_imu_gap_s: expected a number"));
}

TEST(ConfigTest, EveryKeyHasHelp) {
  const auto keys = ConfigKeyHelp();
  size_t total = 0;
  for (const auto& section : Config().ToJson()) total += section.size();
  EXPECT_EQ(keys.size(), total);
  for (const auto& [key, help] : keys) EXPECT_FALSE(help.empty()) << key;
}

}  // namespace
}  // namespace forestinv::config

namespace forestinv::config {
namespace {

// Every shipped preset must resolve: a preset with a stale key would fail for
// every user who passes it.
TEST(ConfigPresetsTest, EveryPresetInConfigsResolves) {
  int presets = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(FORESTINV_SOURCE_DIR) + "/configs")) {
    if (e.path().extension() != ".json") continue;
    ++presets;
    EXPECT_NO_THROW(ResolveConfig(e.path().string(), {})) << e.path();
  }
  EXPECT_GE(presets, 3);
  const Config mid360 = ResolveConfig(std::string(FORESTINV_SOURCE_DIR) + "/configs/livox_mid360.json", {});
  EXPECT_EQ(mid360.input.imu_accel_unit, "g");
}

}  // namespace
}  // namespace forestinv::config
