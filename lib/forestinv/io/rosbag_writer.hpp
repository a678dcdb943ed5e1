#pragma once
// Writes ROS 1 bags (format 2.0, through rosbag_storage) that ROS tools and
// other people's pipelines read like a recording: every connection carries
// the sensor_msgs type, md5sum and full message definition. The simulator
// writes its surveys with it. ROS types stay inside the .cpp.
#include <cstdint>
#include <memory>
#include <string>

#include "forestinv/core/log_messages.hpp"
#include "forestinv/io/pointcloud2_decode.hpp"
#include "forestinv/io/pointcloud2_encode.hpp"

namespace forestinv::io {

// Chunk compression; the names are those the reader reports in LogSummary.
enum class BagCompression { kNone, kBz2, kLz4 };

const char* BagCompressionName(BagCompression compression);  // "none", "bz2", "lz4"
// The inverse of BagCompressionName; throws Error naming `name` and the choices.
BagCompression ParseBagCompression(const std::string& name);

// Times are int64 nanoseconds. `receive_ns` is the time the bag records for a
// message (rosbag's record time, what `rosbag play` replays by) and must be
// positive; header stamps must be >= 0. Every error is an Error naming the
// path (and the topic when writing).
class RosbagWriter {
 public:
  // Creates (or replaces) the bag at `path`.
  RosbagWriter(const std::string& path, BagCompression compression);
  // Closes the bag if Close() was not called; never throws (an error while
  // closing is lost, so call Close() to know the bag is complete).
  ~RosbagWriter();
  RosbagWriter(const RosbagWriter&) = delete;
  RosbagWriter& operator=(const RosbagWriter&) = delete;

  // A sensor_msgs/PointCloud2 with the layout and bytes of `cloud` and the
  // given header (the stamp and frame in `cloud` itself are not used).
  void WritePointCloud2(const std::string& topic, int64_t receive_ns, const RawPointCloud2& cloud,
                        int64_t header_stamp_ns, const std::string& frame_id);
  // The same for an encoded cloud, also carrying its is_dense flag.
  void WritePointCloud2(const std::string& topic, int64_t receive_ns, const EncodedCloud& cloud,
                        int64_t header_stamp_ns, const std::string& frame_id);
  // A sensor_msgs/Imu stamped sample.stamp_ns. The stored acceleration is
  // sample.accel_m_s2 * accel_scale: 1 for m/s² (the message's unit), or
  // 1 / 9.80665 for g as Livox's built-in IMU publishes. Without an
  // orientation, orientation_covariance[0] is -1 (REP 145).
  void WriteImu(const std::string& topic, int64_t receive_ns, const ImuSample& sample, double accel_scale,
                const std::string& frame_id);
  // A sensor_msgs/NavSatFix stamped fix.stamp_ns, service GPS, with a
  // diagonal covariance when any variance is given (else type UNKNOWN).
  void WriteNavSatFix(const std::string& topic, int64_t receive_ns, const GnssFix& fix,
                      const std::string& frame_id);

  // Writes the index and closes the file; the bag is valid only after this.
  // Further calls do nothing; writing after it throws.
  void Close();

  const std::string& path() const;
  uint64_t MessagesWritten() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace forestinv::io
