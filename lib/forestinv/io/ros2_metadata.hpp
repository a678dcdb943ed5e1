#pragma once
// rosbag2's metadata.yaml: which storage plugin wrote the bag, its files in
// order, its topics and their types, and whether files or messages are
// compressed. Read with a small parser for the YAML subset rosbag2 (yaml-cpp)
// emits — block maps and sequences, plain and quoted scalars, block scalars —
// so no YAML library is needed; unknown keys are ignored, as rosbag2 does.
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::io {

struct Ros2TopicMetadata {
  std::string name, type;                   // "/points", "sensor_msgs/msg/PointCloud2"
  std::string serialization_format = "cdr";
  uint64_t message_count = 0;
};

struct Ros2BagMetadata {
  int version = 5;
  std::string storage_identifier;  // "mcap" or "sqlite3"
  std::vector<std::string> relative_file_paths;
  std::vector<Ros2TopicMetadata> topics;
  int64_t starting_time_ns = 0, duration_ns = 0;
  uint64_t message_count = 0;
  std::string compression_format;  // "" or "zstd"
  std::string compression_mode;    // "", "FILE" or "MESSAGE"
};

// Throws Error "<path>: ..." (line number included) when the file cannot be
// read, is not YAML of this shape, or lacks rosbag2_bagfile_information.
Ros2BagMetadata ReadRos2Metadata(const std::string& path);
// Parses the text of a metadata.yaml; `where` prefixes errors.
Ros2BagMetadata ParseRos2Metadata(const std::string& text, const std::string& where);
// Writes a metadata.yaml that rosbag2 (Humble and later) reads.
void WriteRos2Metadata(const std::string& path, const Ros2BagMetadata& metadata);

}  // namespace forestinv::io
