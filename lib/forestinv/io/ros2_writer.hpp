#pragma once
// Writes ROS 2 bags as `ros2 bag record` does: a folder with metadata.yaml and
// <folder>_0.mcap (or .db3), more files when split, messages CDR-serialized
// (ros2_messages.hpp) with the sensor_msgs/msg types. The simulator writes
// `--format mcap|db3` surveys with it; tests use its options to produce the
// variants a reader meets (big-endian CDR, tiny chunks, no summary, splits).
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "forestinv/core/log_messages.hpp"
#include "forestinv/io/pointcloud2_decode.hpp"
#include "forestinv/io/pointcloud2_encode.hpp"

namespace forestinv::io {

enum class Ros2Storage { kMcap, kSqlite3 };

struct Ros2WriterOptions {
  Ros2Storage storage = Ros2Storage::kMcap;
  std::string mcap_compression = "zstd";  // "" (none), "zstd", "lz4"
  uint64_t mcap_chunk_size_bytes = 1 << 20;
  bool mcap_summary = true;
  bool big_endian_cdr = false;
  bool write_metadata = true;      // metadata.yaml; false leaves the bare storage file(s)
  uint64_t split_every_messages = 0;  // start a new file after this many (0: one file)
};

class Ros2BagWriter {
 public:
  // Creates `folder` (replacing nothing: it must not hold a bag). Throws Error naming it.
  Ros2BagWriter(const std::string& folder, const Ros2WriterOptions& options);
  ~Ros2BagWriter();  // closes without throwing
  Ros2BagWriter(const Ros2BagWriter&) = delete;
  Ros2BagWriter& operator=(const Ros2BagWriter&) = delete;

  void WritePointCloud2(const std::string& topic, int64_t receive_ns, const RawPointCloud2& cloud,
                        int64_t header_stamp_ns, const std::string& frame_id, bool is_dense = false);
  void WritePointCloud2(const std::string& topic, int64_t receive_ns, const EncodedCloud& cloud,
                        int64_t header_stamp_ns, const std::string& frame_id);
  // As RosbagWriter::WriteImu: acceleration stored as sample.accel_m_s2 * accel_scale.
  void WriteImu(const std::string& topic, int64_t receive_ns, const ImuSample& sample, double accel_scale,
                const std::string& frame_id);
  void WriteNavSatFix(const std::string& topic, int64_t receive_ns, const GnssFix& fix, const std::string& frame_id);
  // Already serialized bytes of any type and encoding.
  void WriteSerialized(const std::string& topic, const std::string& type, int64_t receive_ns,
                       const std::vector<uint8_t>& bytes, const std::string& serialization_format = "cdr");

  // Closes the storage and writes metadata.yaml. Further calls do nothing.
  void Close();
  const std::vector<std::string>& files() const { return files_; }  // paths written

 private:
  struct Storage;
  void OpenFile();
  std::string folder_;
  Ros2WriterOptions options_;
  std::unique_ptr<Storage> storage_;
  std::vector<std::string> files_;
  struct TopicCount {
    std::string type, format;
    uint64_t count = 0;
  };
  std::vector<std::pair<std::string, TopicCount>> topics_;
  uint64_t messages_ = 0, file_messages_ = 0;
  int64_t first_ns_ = 0, last_ns_ = 0;
  bool closed_ = false;
};

// Converts a ROS 1 bag's PointCloud2, Imu and NavSatFix messages (other
// topics are left out) into a ROS 2 bag folder, keeping receive times,
// header stamps, frames and point bytes.
void ConvertRosbagToRos2(const std::string& bag_path, const std::string& folder, const Ros2WriterOptions& options);

}  // namespace forestinv::io
