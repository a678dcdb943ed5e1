#pragma once
// A ROS 2 bag as a stream of serialized messages: a folder with metadata.yaml
// and its storage files (MCAP or sqlite3, one or several, merged in receive
// time order), or one .mcap / .db3 file on its own. Topic types come from the
// MCAP schemas or the .db3 topics table, else from metadata.yaml. Per-message
// zstd compression (rosbag2 compression_mode MESSAGE) is undone here. It hands
// out CDR bytes; ros2_messages.hpp knows the types.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "forestinv/io/mcap_compression.hpp"
#include "forestinv/io/rosbag_backend.hpp"

namespace forestinv::io {

// A folder holding metadata.yaml or .mcap/.db3 files, metadata.yaml itself, or
// a file starting with the MCAP or SQLite magic.
bool IsRos2Bag(const std::string& path);

struct Ros2TopicInfo {
  TopicSummary summary;
  std::string serialization_format;  // "cdr"
};

class Ros2BagBackend : public BagBackend {
 public:
  // Throws Error naming the path: no such file, not a ROS 2 bag, a file the
  // metadata lists but is missing, a corrupt file.
  explicit Ros2BagBackend(const std::string& path);
  ~Ros2BagBackend() override;

  std::vector<TopicSummary> Topics() override;
  std::vector<std::string> Compressions() override;
  void Start(const std::vector<std::string>& topics) override;
  bool Next(RawBagMessage* m) override;

  const std::vector<Ros2TopicInfo>& TopicInfo() const { return topics_; }
  const std::string& format() const { return format_; }  // "ROS2 bag (MCAP, 1 file)"
  const std::string& path() const { return path_; }       // the folder or file given
  uint64_t size_bytes() const { return size_bytes_; }
  // What a user should know about how the bag was read (linear scans, no metadata.yaml).
  const std::vector<std::string>& notes() const { return notes_; }
  // Set when a file ends in a record cut off (a recording killed): what was readable.
  const std::string& truncation() const { return truncation_; }

  class Source;  // one storage file

 private:
  std::string path_, format_, truncation_;
  uint64_t size_bytes_ = 0;
  std::vector<std::string> notes_;
  std::vector<Ros2TopicInfo> topics_;
  std::vector<std::unique_ptr<Source>> sources_;
  std::vector<bool> has_head_;
  std::vector<RawBagMessage> heads_;
  int last_ = -1;  // the source whose head was handed out last
  bool message_zstd_ = false;
  Decompressor decompressor_;
  std::vector<uint8_t> buffer_;
};

}  // namespace forestinv::io
