#pragma once
// Copies a ROS 1 bag message by message through an edit, to make the faults
// a real survey can carry (tests/faults/): stamps moved, messages dropped,
// duplicated or reordered, PointCloud2 layouts that contradict their data.
// The header is ROS-free; the .cpp goes through rosbag::Bag.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "forestinv/io/pointcloud2_decode.hpp"

namespace forestinv::testing {

// One message. Edits change the fields; the rest of the message (IMU values,
// GNSS position) is kept from the original.
struct BagRecord {
  enum class Kind { kCloud, kImu, kFix, kOther };
  Kind kind = Kind::kOther;
  std::string topic;
  int64_t receive_ns = 0;  // the time the bag records
  int64_t stamp_ns = 0;    // header stamp (clouds, IMU, GNSS)
  // PointCloud2 only: the layout as stored and its point bytes.
  uint32_t height = 0, width = 0, point_step = 0, row_step = 0;
  std::vector<io::RawPointField> fields;
  std::vector<uint8_t> data;
  std::shared_ptr<const void> original;  // the message as read (internal)
};

// Returns the records to write in place of `record` (none drops it, two
// duplicate it). Called in the bag's receive-time order with the message's
// index on its topic (0-based).
using BagEdit = std::function<std::vector<BagRecord>(const BagRecord& record, size_t index_on_topic)>;

// Writes `out` (uncompressed chunks) with every message of `in` passed
// through `edit`, in the order the edits return them.
void RewriteBag(const std::string& in, const std::string& out, const BagEdit& edit);

}  // namespace forestinv::testing
