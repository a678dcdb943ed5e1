#include "forestinv/io/ros2_writer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using testing::ScratchDir;

// The damaged bags the ROS 1 reader is tested on (the fuzzers' crashing
// inputs), each with an index in the file.
std::vector<fs::path> DamagedBags() {
  const fs::path source(FORESTINV_SOURCE_DIR);
  std::vector<fs::path> bags = {source / "tests/io/regressions/index-connection-data-field-past-its-end.bag"};
  for (const auto& e : fs::directory_iterator(source / "tests/fuzz/regressions/rosbag_reader")) bags.push_back(e.path());
  std::sort(bags.begin(), bags.end());
  return bags;
}

// ConvertRosbagToRos2 reads a bag through rosbag's index as the reader does,
// with the same checks before rosbag reads it; each damaged bag is an Error
// naming it, not a crash or rosbag's own exception.
TEST(ConvertRosbagToRos2, DamagedBagsAreAnErrorNamingThem) {
  ScratchDir dir;
  int k = 0;
  for (const fs::path& bag : DamagedBags()) {
    SCOPED_TRACE(bag.string());
    const std::string copy = dir / ("bag" + std::to_string(k) + ".bag");
    fs::copy_file(bag, copy);
    const std::string error =
        testing::ErrorOf([&] { ConvertRosbagToRos2(copy, dir / ("ros2_" + std::to_string(k)), Ros2WriterOptions{}); });
    EXPECT_THAT(error, StartsWith(copy + ": "));
    ++k;
  }
}

TEST(ConvertRosbagToRos2, DamagedIndexIsRefusedBeforeRosbagReadsIt) {
  ScratchDir dir;
  const std::string bag =
      std::string(FORESTINV_SOURCE_DIR) + "/tests/io/regressions/index-connection-data-field-past-its-end.bag";
  EXPECT_EQ(testing::ErrorOf([&] { ConvertRosbagToRos2(bag, dir / "ros2", Ros2WriterOptions{}); }),
            bag + ": damaged index (malformed connection header in the index at byte 11431)");
  EXPECT_FALSE(fs::exists(dir / "ros2"));
}

}  // namespace
}  // namespace forestinv::io
