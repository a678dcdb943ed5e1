#include "forestinv/pipeline/manifest.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

using ::forestinv::testing::ScratchDir;

TEST(ManifestTest, SaveLoadRoundTrip) {
  ScratchDir dir;
  Manifest m;
  m.log_path = "/data/survey.bag";
  m.log_fingerprint = {123, 456, "abcdef0123456789"};
  StageRecord r;
  r.status = "ok";
  r.version = 3;
  r.params = {{"eps_m", 0.3}};
  r.params_hash = ParamsHash(r.params);
  r.inputs["@log"] = m.log_fingerprint;
  r.outputs["cluster/trees.csv"] = {10, 20, "00000000000000ff"};
  r.duration_s = 1.5;
  r.metrics = {{"trees", 42}};
  m.stages["cluster"] = r;
  m.Save(dir / "manifest.json");

  const Manifest back = Manifest::Load(dir / "manifest.json");
  EXPECT_EQ(back.log_path, m.log_path);
  EXPECT_EQ(back.log_fingerprint, m.log_fingerprint);
  const StageRecord& b = back.stages.at("cluster");
  EXPECT_EQ(b.version, 3);
  EXPECT_EQ(b.params_hash, r.params_hash);
  EXPECT_EQ(b.outputs.at("cluster/trees.csv"), r.outputs.at("cluster/trees.csv"));
  EXPECT_EQ(b.metrics["trees"], 42);
  EXPECT_FALSE(std::filesystem::exists(dir / "manifest.json.tmp"));
}

TEST(ManifestTest, MissingIsEmptyCorruptIsAnErrorNamingTheFile) {
  ScratchDir dir;
  EXPECT_TRUE(Manifest::Load(dir / "none.json").stages.empty());
  ::forestinv::testing::WriteFile(dir / "bad.json", "{\"format\": 1, \"stages\": [");
  try {
    Manifest::Load(dir / "bad.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(dir / "bad.json"));
  }
}

TEST(ManifestTest, ParamsHashDependsOnValues) {
  EXPECT_EQ(ParamsHash({{"a", 1}}), ParamsHash({{"a", 1}}));
  EXPECT_NE(ParamsHash({{"a", 1}}), ParamsHash({{"a", 2}}));
}

}  // namespace
}  // namespace forestinv::pipeline
