// The parsers under fuzzing, called as forestinv calls them (fuzz_targets.hpp).
#include "fuzz/fuzz_targets.hpp"

#include <ros/serialization.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>

#include "forestinv/config/config.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/io/bag_scanner.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/db3_reader.hpp"
#include "forestinv/io/las.hpp"
#include "forestinv/io/mcap_reader.hpp"
#include "forestinv/io/pcd.hpp"
#include "forestinv/io/ply.hpp"
#include "forestinv/io/pointcloud2_decode.hpp"
#include "forestinv/io/ros2_messages.hpp"
#include "forestinv/io/ros2_metadata.hpp"
#include "forestinv/io/rosbag_messages.hpp"
#include "forestinv/io/survey_reader.hpp"
#include "fuzz/fuzz_input.hpp"

namespace forestinv::fuzz {
namespace {

// Bounds the work per input so that a long input stays fast to run; the
// parsers themselves must stay bounded by the input size.
constexpr size_t kMaxMessages = 200;

// Reads little-endian integers off the front of the input, zero past its end.
class ByteSource {
 public:
  ByteSource(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  template <class T>
  T Take() {
    T v{};
    const size_t n = std::min(sizeof(T), size_ - pos_);
    std::memcpy(&v, data_ + pos_, n);
    pos_ += n;
    return v;
  }
  const uint8_t* rest() const { return data_ + pos_; }
  size_t rest_size() const { return size_ - pos_; }

 private:
  const uint8_t* data_;
  size_t size_, pos_ = 0;
};

void DecodeAll(const io::RawPointCloud2& cloud, const std::string& point_time) {
  io::PointCloud2DecodeOptions options;
  options.point_time = point_time;
  const io::PointCloud2DecodeResult r = io::DecodePointCloud2(cloud, options, "fuzz");
  r.scan.cloud.CheckConsistent();
  // As the reader does (message_log_reader.cpp, PullScan) unless input.skip_empty_scans.
  if (r.scan.cloud.empty()) throw Error("fuzz: scan has no valid points");
}

}  // namespace

void FuzzRosbagScanner(const uint8_t* data, size_t size) {
  const std::string path = WriteInput(data, size, ".bag");
  const io::BagFileHead head = io::ReadBagFileHead(path);
  if (!head.is_bag) return;
  if (head.IndexInFile()) io::ReadChunkCompressions(path, head);
  io::BagScanner scanner(path);
  // The reader refuses a bag the scanner could not read to its end (unless
  // --allow-truncated); so does this target, after reading what it could.
  const std::string stop = scanner.stop_reason();
  size_t n = 0;
  for (const auto& e : scanner.entries()) {
    if (++n > kMaxMessages) break;
    if (scanner.FindConnection(e.connection_id) == nullptr) throw Error("entry without connection");
    const auto bytes = scanner.Read(e);
    if (bytes.second != e.size) throw Error("Read() size differs from the index");
  }
  if (!stop.empty()) throw Error(path + ": " + stop);
}

void FuzzRosbagReader(const uint8_t* data, size_t size) {
  const std::string path = WriteInput(data, size, ".bag");
  config::InputOptions options;
  options.allow_truncated = true;
  auto reader = io::OpenSurvey(path, options);
  io::LogMessage m;
  for (size_t n = 0; n < kMaxMessages && reader->Next(&m); ++n) {
  }
}

void FuzzRos1Messages(const uint8_t* data, size_t size) {
  if (size == 0) return;
  const std::string topic = "/fuzz";
  const io::RawBagMessage m{&topic, 0, data + 1, uint32_t(size - 1)};
  // The codec's documented failure is ros::serialization's
  // StreamOverrunException, which the reader turns into an Error naming the
  // message (rosbag_reader.cpp, CutShortIsBad).
  try {
    switch (data[0] % 3) {
      case 0:
        DecodeAll(io::ParsePointCloud2(m), "auto");
        break;
      case 1:
        io::ParseImu(m);
        break;
      default:
        io::ParseNavSatFix(m);
    }
  } catch (const ros::serialization::StreamOverrunException& e) {
    throw Error(std::string("message cut short (") + e.what() + ")");
  }
}

void FuzzMcap(const uint8_t* data, size_t size) {
  const std::string path = WriteInput(data, size, ".mcap");
  io::McapReader reader(path);
  size_t n = 0;
  for (const auto& ref : reader.messages()) {
    if (++n > kMaxMessages) break;
    const io::McapReader::Message m = reader.Read(ref);
    if (m.size > 0 && m.data == nullptr) throw Error("message without bytes");
  }
}

void FuzzCdrMessages(const uint8_t* data, size_t size) {
  if (size == 0) return;
  switch (data[0] % 3) {
    case 0:
      DecodeAll(io::ParsePointCloud2Cdr(data + 1, size - 1), "auto");
      break;
    case 1:
      io::ParseImuCdr(data + 1, size - 1);
      break;
    default:
      io::ParseNavSatFixCdr(data + 1, size - 1);
  }
}

void FuzzPointCloud2Layout(const uint8_t* data, size_t size) {
  // A layout made of the first bytes (dimensions, steps, up to 8 fields with
  // a standard or fuzzed name), the rest is the point data.
  static const char* const kNames[] = {"x", "y", "z", "intensity", "t", "time", "timestamp", "ring",
                                       "line", "tag", "reflectivity", "offset_time"};
  static const char* const kPointTime[] = {"auto", "none", "velodyne", "ouster", "livox", "hesai"};
  ByteSource in(data, size);
  io::RawPointCloud2 cloud;
  cloud.stamp_ns = in.Take<int64_t>();
  cloud.height = in.Take<uint8_t>();
  cloud.width = in.Take<uint16_t>();
  cloud.point_step = in.Take<uint8_t>();
  cloud.row_step = in.Take<uint16_t>();
  cloud.is_bigendian = in.Take<uint8_t>() & 1;
  const std::string point_time = kPointTime[in.Take<uint8_t>() % 6];
  const int num_fields = in.Take<uint8_t>() % 9;
  for (int i = 0; i < num_fields; ++i) {
    io::RawPointField f;
    f.name = kNames[in.Take<uint8_t>() % 12];
    f.offset = in.Take<uint8_t>();
    f.datatype = in.Take<uint8_t>() % 10;
    f.count = in.Take<uint8_t>() % 4;
    cloud.fields.push_back(f);
  }
  cloud.data = in.rest();
  cloud.data_size = in.rest_size();
  DecodeAll(cloud, point_time);
}

void FuzzDb3(const uint8_t* data, size_t size) {
  const std::string path = WriteInput(data, size, ".db3");
  io::Db3Reader reader(path);
  std::vector<int64_t> ids;
  for (const auto& t : reader.topics()) ids.push_back(t.id);
  reader.Start(ids);
  int64_t topic = 0, stamp = 0;
  const uint8_t* bytes = nullptr;
  size_t n = 0, bytes_size = 0;
  while (n++ < kMaxMessages && reader.Next(&topic, &stamp, &bytes, &bytes_size)) {
  }
}

void FuzzRos2Metadata(const uint8_t* data, size_t size) {
  io::ParseRos2Metadata(std::string(reinterpret_cast<const char*>(data), size), "fuzz/metadata.yaml");
}

void FuzzLas(const uint8_t* data, size_t size) {
  const std::string path = WriteInput(data, size, ".las");
  io::ReadLasHeader(path);
  io::LasHeader header;
  const PointCloud cloud = io::ReadLas(path, &header);
  cloud.CheckConsistent();
  if (cloud.size() != header.point_count) throw Error("point count differs from the header");
}

void FuzzPcd(const uint8_t* data, size_t size) {
  const std::string path = WriteInput(data, size, ".pcd");
  io::ReadPcd(path).CheckConsistent();
}

void FuzzPly(const uint8_t* data, size_t size) {
  const std::string path = WriteInput(data, size, ".ply");
  io::ReadPly(path).CheckConsistent();
}

void FuzzConfig(const uint8_t* data, size_t size) {
  const std::string path = WriteInput(data, size, ".json");
  config::ResolveConfig(path, {});
}

const std::vector<FuzzTarget>& FuzzTargets() {
  static const std::vector<FuzzTarget> targets = {
      {"rosbag_scanner", FuzzRosbagScanner}, {"rosbag_reader", FuzzRosbagReader},
      {"ros1_messages", FuzzRos1Messages},   {"mcap", FuzzMcap},
      {"cdr_messages", FuzzCdrMessages},     {"pointcloud2_layout", FuzzPointCloud2Layout},
      {"db3", FuzzDb3},                      {"ros2_metadata", FuzzRos2Metadata},
      {"las", FuzzLas},                      {"pcd", FuzzPcd},
      {"ply", FuzzPly},                      {"config", FuzzConfig},
  };
  return targets;
}

}  // namespace forestinv::fuzz
