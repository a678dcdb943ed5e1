// metadata.yaml as rosbag2 writes it (Humble: QoS as one quoted string;
// Jazzy: QoS as a sequence, type hashes, custom data), our writer's output,
// and errors that name the file and line.
#include "forestinv/io/ros2_metadata.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"
#include "support/test_support.hpp"

namespace forestinv::io {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr const char* kHumble = R"(
rosbag2_bagfile_information:
  version: 5
  storage_identifier: sqlite3
  duration:
    nanoseconds: 12500000000
  starting_time:
    nanoseconds_since_epoch: 1700000000123456789
  message_count: 2625
  topics_with_message_count:
    - topic_metadata:
        name: /livox/imu
        type: sensor_msgs/msg/Imu
        serialization_format: cdr
        offered_qos_profiles: "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 9223372036\n    nsec: 854775807\n  avoid_ros_namespace_conventions: false"
      message_count: 2500
    - topic_metadata:
        name: "/livox/lidar"
        type: sensor_msgs/msg/PointCloud2
        serialization_format: cdr
        offered_qos_profiles: ''
      message_count: 125
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - survey_0.db3
    - survey_1.db3
  files:
    - path: survey_0.db3
      starting_time:
        nanoseconds_since_epoch: 1700000000123456789
      duration:
        nanoseconds: 6000000000
      message_count: 1300
)";

// Jazzy: QoS profiles as a block sequence at the key's own indentation,
// comments, a block scalar and flow collections.
constexpr const char* kJazzy = R"(rosbag2_bagfile_information:
  version: 9   # bumped with every rosbag2 release
  storage_identifier: mcap
  duration:
    nanoseconds: 100
  starting_time:
    nanoseconds_since_epoch: 5
  message_count: 3
  topics_with_message_count:
  - topic_metadata:
      name: /ouster/points
      type: sensor_msgs/msg/PointCloud2
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 10
        reliability: best_effort
      type_description_hash: RIHS01_9198cabf7da3796ae6fe19c4cb3bdd3525492988c70522628af5daa124bae2b5
    message_count: 3
  compression_format: zstd
  compression_mode: MESSAGE
  relative_file_paths:
  - bag_0.mcap
  files: []
  custom_data: {}
  ros_distro: jazzy
  notes: |
    recorded by hand
    on a windy day
)";

TEST(Ros2Metadata, ReadsHumbleStyle) {
  const Ros2BagMetadata m = ParseRos2Metadata(kHumble, "metadata.yaml");
  EXPECT_EQ(m.version, 5);
  EXPECT_EQ(m.storage_identifier, "sqlite3");
  EXPECT_EQ(m.duration_ns, 12'500'000'000);
  EXPECT_EQ(m.starting_time_ns, 1'700'000'000'123'456'789);
  EXPECT_EQ(m.message_count, 2625u);
  ASSERT_EQ(m.topics.size(), 2u);
  EXPECT_EQ(m.topics[0].name, "/livox/imu");
  EXPECT_EQ(m.topics[0].type, "sensor_msgs/msg/Imu");
  EXPECT_EQ(m.topics[0].message_count, 2500u);
  EXPECT_EQ(m.topics[1].name, "/livox/lidar");
  EXPECT_EQ(m.topics[1].serialization_format, "cdr");
  EXPECT_EQ(m.relative_file_paths, (std::vector<std::string>{"survey_0.db3", "survey_1.db3"}));
  EXPECT_EQ(m.compression_mode, "");
}

TEST(Ros2Metadata, ReadsJazzyStyle) {
  const Ros2BagMetadata m = ParseRos2Metadata(kJazzy, "metadata.yaml");
  EXPECT_EQ(m.version, 9);
  EXPECT_EQ(m.storage_identifier, "mcap");
  ASSERT_EQ(m.topics.size(), 1u);
  EXPECT_EQ(m.topics[0].name, "/ouster/points");
  EXPECT_EQ(m.topics[0].type, "sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(m.topics[0].message_count, 3u);
  EXPECT_EQ(m.compression_format, "zstd");
  EXPECT_EQ(m.compression_mode, "MESSAGE");
  EXPECT_EQ(m.relative_file_paths, std::vector<std::string>{"bag_0.mcap"});
}

TEST(Ros2Metadata, WriterOutputReadsBack) {
  testing::ScratchDir dir;
  Ros2BagMetadata m;
  m.storage_identifier = "mcap";
  m.relative_file_paths = {"a_0.mcap", "a_1.mcap"};
  m.topics = {{"/points", "sensor_msgs/msg/PointCloud2", "cdr", 10}, {"/imu", "sensor_msgs/msg/Imu", "cdr", 400}};
  m.starting_time_ns = 123;
  m.duration_ns = 456;
  m.message_count = 410;
  WriteRos2Metadata(dir / "metadata.yaml", m);
  const Ros2BagMetadata back = ReadRos2Metadata(dir / "metadata.yaml");
  EXPECT_EQ(back.storage_identifier, "mcap");
  EXPECT_EQ(back.relative_file_paths, m.relative_file_paths);
  ASSERT_EQ(back.topics.size(), 2u);
  EXPECT_EQ(back.topics[1].name, "/imu");
  EXPECT_EQ(back.topics[1].message_count, 400u);
  EXPECT_EQ(back.starting_time_ns, 123);
  EXPECT_EQ(back.duration_ns, 456);
  EXPECT_EQ(back.message_count, 410u);
}

TEST(Ros2Metadata, ErrorsNameTheFileAndLine) {
  auto error = [](const std::string& text) {
    try {
      ParseRos2Metadata(text, "bag/metadata.yaml");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(error("something_else:\n  version: 5\n"), StartsWith("bag/metadata.yaml: no rosbag2_bagfile_information"));
  EXPECT_THAT(error("rosbag2_bagfile_information:\n  version: five\n"),
              StartsWith("bag/metadata.yaml: version = \"five\" is not an integer"));
  EXPECT_THAT(error("rosbag2_bagfile_information:\n  version: 5\n  just words\n"),
              StartsWith("bag/metadata.yaml: line 3: expected \"key: value\""));
  EXPECT_THAT(error("rosbag2_bagfile_information:\n  name: \"open\n"), HasSubstr("line 2: unterminated"));
  EXPECT_THAT([] { ReadRos2Metadata("/nonexistent/metadata.yaml"); },
              ::testing::ThrowsMessage<Error>(StartsWith("/nonexistent/metadata.yaml: cannot read")));
}

}  // namespace
}  // namespace forestinv::io
