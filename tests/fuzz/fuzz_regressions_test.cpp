// Every input a fuzzer crashed, hung or ran out of memory on, kept in
// tests/fuzz/regressions/<target>/ once fixed: fed to the same parser in the
// ordinary build, each must now be refused with a forestinv::Error — not
// crash, hang (the ctest timeout) or throw anything else.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "forestinv/core/error.hpp"
#include "fuzz/fuzz_targets.hpp"

namespace forestinv::fuzz {
namespace {

namespace fs = std::filesystem;

const fs::path kRegressions = fs::path(FORESTINV_SOURCE_DIR) / "tests/fuzz/regressions";

std::vector<uint8_t> Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

class FuzzRegressionTest : public ::testing::TestWithParam<FuzzTarget> {};

TEST_P(FuzzRegressionTest, EveryKeptInputIsRefusedWithAnError) {
  const FuzzTarget& target = GetParam();
  const fs::path dir = kRegressions / target.name;
  std::vector<fs::path> files;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  }
  if (files.empty()) GTEST_SKIP() << "no crashing input kept for " << target.name;
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    const std::vector<uint8_t> bytes = Slurp(file);
    EXPECT_THROW(target.run(bytes.data(), bytes.size()), Error) << file;
  }
}

std::string TargetName(const ::testing::TestParamInfo<FuzzTarget>& target) { return target.param.name; }

INSTANTIATE_TEST_SUITE_P(Targets, FuzzRegressionTest, ::testing::ValuesIn(FuzzTargets()), TargetName);

TEST(FuzzRegressionFolderTest, EveryFolderNamesATarget) {
  std::set<std::string> names;
  for (const FuzzTarget& t : FuzzTargets()) names.insert(t.name);
  for (const auto& e : fs::directory_iterator(kRegressions)) {
    if (e.is_directory()) {
      EXPECT_TRUE(names.count(e.path().filename().string())) << e.path();
    }
  }
}

}  // namespace
}  // namespace forestinv::fuzz
