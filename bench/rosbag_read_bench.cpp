// Throughput of reading ROS 1 bags: a synthetic bag of 200 Ouster-style scans of
// 20,000 points (plus 200 Hz IMU) is written once to a temp folder, then read
// through io::OpenSurvey (rosbag_storage, uncompressed and lz4), through the
// linear scanner (the same bag with its index cut off), and decoded without a
// bag at all. Figures: scans/s and points/s.
//
// The bag is written by a small writer of the v2.0 format below rather than by
// rosbag::Bag, whose headers need pluginlib's include path, which bench targets
// do not get; rosbag reads what it writes, so the format is checked as well.
#include <benchmark/benchmark.h>
#include <roslz4/lz4s.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "forestinv/io/pointcloud2_decode.hpp"
#include "forestinv/io/survey_reader.hpp"

namespace {

namespace fs = std::filesystem;
using forestinv::io::LogMessage;

constexpr int kScans = 200;
constexpr uint32_t kPoints = 20000;
constexpr int64_t kStartNs = 1'700'000'000'000'000'000;
constexpr int64_t kScanPeriodNs = 100'000'000;

// Ouster OS-1 layout: x y z intensity (float32), t (uint32 ns), reflectivity, ring (uint16).
sensor_msgs::PointCloud2 MakeScan(int64_t stamp_ns) {
  sensor_msgs::PointCloud2 msg;
  msg.header.stamp.fromNSec(uint64_t(stamp_ns));
  msg.header.frame_id = "os_lidar";
  const std::pair<const char*, std::pair<uint32_t, uint8_t>> fields[] = {
      {"x", {0, 7}},          {"y", {4, 7}},  {"z", {8, 7}},
      {"intensity", {12, 7}}, {"t", {16, 6}}, {"reflectivity", {20, 4}},
      {"ring", {22, 4}}};
  for (const auto& [name, layout] : fields) {
    sensor_msgs::PointField f;
    f.name = name;
    f.offset = layout.first;
    f.datatype = layout.second;
    f.count = 1;
    msg.fields.push_back(f);
  }
  msg.height = 1;
  msg.width = kPoints;
  msg.point_step = 32;  // Ouster pads its points to 32 bytes too
  msg.row_step = msg.point_step * kPoints;
  msg.data.assign(msg.row_step, 0);
  for (uint32_t i = 0; i < kPoints; ++i) {
    uint8_t* p = msg.data.data() + i * msg.point_step;
    const double azimuth = 2 * M_PI * i / kPoints, range = 2.0 + (i * 7919 % 1000) * 0.018;
    const float xyzi[4] = {float(range * std::cos(azimuth)), float(range * std::sin(azimuth)),
                           float((i % 64) * 0.05 - 1.6), float(i % 256)};
    const uint32_t t = i * (kScanPeriodNs / kPoints);
    const uint16_t reflectivity = 100, ring = uint16_t(i % 64);
    std::memcpy(p, xyzi, 16);
    std::memcpy(p + 16, &t, 4);
    std::memcpy(p + 20, &reflectivity, 2);
    std::memcpy(p + 22, &ring, 2);
  }
  return msg;
}

// Writes an indexed bag (Bags/Format/2.0): each chunk holds the connection
// records of its new connections and the message data records, is followed by
// one index data record per connection, and the file ends with the connection
// and chunk info records that the file header's index_pos points at.
class MiniBagWriter {
 public:
  MiniBagWriter(const std::string& path, bool lz4) : out_(path, std::ios::binary), lz4_(lz4) {
    out_.write("#ROSBAG V2.0\n", 13);
    WriteFileHeader(0, 0, 0);
  }
  template <class Msg>
  uint32_t AddConnection(const std::string& topic) {
    connections_.push_back({topic, ros::message_traits::DataType<Msg>::value(),
                            ros::message_traits::MD5Sum<Msg>::value(),
                            ros::message_traits::Definition<Msg>::value(), false});
    return uint32_t(connections_.size() - 1);
  }
  template <class Msg>
  void Write(uint32_t conn, int64_t time_ns, const Msg& msg) {
    if (!connections_[conn].written) {
      AppendConnection(&chunk_, conn);
      connections_[conn].written = true;
    }
    const uint32_t size = ros::serialization::serializationLength(msg);
    std::vector<uint8_t> bytes(size);
    ros::serialization::OStream stream(bytes.data(), size);
    ros::serialization::serialize(stream, msg);
    if (chunk_index_.empty()) chunk_start_ns_ = chunk_end_ns_ = time_ns;
    chunk_index_[conn].push_back({time_ns, uint32_t(chunk_.size())});
    chunk_start_ns_ = std::min(chunk_start_ns_, time_ns);
    chunk_end_ns_ = std::max(chunk_end_ns_, time_ns);
    AppendRecord(&chunk_, {Field("op", uint8_t(0x02)), Field("conn", conn), Time("time", time_ns)},
                 std::string(bytes.begin(), bytes.end()));
    if (chunk_.size() > 768 * 1024) FlushChunk();
  }
  void Close() {
    FlushChunk();
    const uint64_t index_pos = uint64_t(out_.tellp());
    std::string index;
    for (uint32_t c = 0; c < connections_.size(); ++c) AppendConnection(&index, c);
    for (const auto& info : chunks_) {
      std::string counts;
      for (const auto& [conn, count] : info.counts) counts += Raw(conn) + Raw(count);
      AppendRecord(&index,
                   {Field("op", uint8_t(0x06)), Field("ver", uint32_t(1)), Field("chunk_pos", info.pos),
                    Time("start_time", info.start_ns), Time("end_time", info.end_ns),
                    Field("count", uint32_t(info.counts.size()))},
                   counts);
    }
    out_.write(index.data(), std::streamsize(index.size()));
    out_.seekp(13);
    WriteFileHeader(index_pos, uint32_t(connections_.size()), uint32_t(chunks_.size()));
    out_.close();
    if (!out_) throw std::runtime_error("MiniBagWriter: write failed");
  }

 private:
  struct Connection {
    std::string topic, type, md5sum, definition;
    bool written;
  };
  struct ChunkInfo {
    uint64_t pos;
    int64_t start_ns, end_ns;
    std::map<uint32_t, uint32_t> counts;
  };
  template <class T>
  static std::string Raw(T v) {
    return std::string(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  static std::string Field(const std::string& name, const std::string& value) {
    return Raw(uint32_t(name.size() + 1 + value.size())) + name + "=" + value;
  }
  template <class T>
  static std::string Field(const std::string& name, T v) {
    return Field(name, Raw(v));
  }
  static std::string Time(const std::string& name, int64_t ns) {
    return Field(name, Raw(uint32_t(ns / 1000000000)) + Raw(uint32_t(ns % 1000000000)));
  }
  static void AppendRecord(std::string* out, const std::vector<std::string>& fields,
                           const std::string& data) {
    std::string header;
    for (const auto& f : fields) header += f;
    *out += Raw(uint32_t(header.size())) + header + Raw(uint32_t(data.size())) + data;
  }
  void AppendConnection(std::string* out, uint32_t conn) const {
    const Connection& c = connections_[conn];
    const std::string data = Field("topic", c.topic) + Field("type", c.type) + Field("md5sum", c.md5sum) +
                             Field("message_definition", c.definition);
    AppendRecord(out, {Field("op", uint8_t(0x07)), Field("conn", conn), Field("topic", c.topic)}, data);
  }
  // The header record always fills 4096 bytes, so it can be rewritten in place.
  void WriteFileHeader(uint64_t index_pos, uint32_t conn_count, uint32_t chunk_count) {
    std::string header = Field("op", uint8_t(0x03)) + Field("index_pos", index_pos) +
                         Field("conn_count", conn_count) + Field("chunk_count", chunk_count);
    const std::string padding(4096 - 8 - header.size(), ' ');
    std::string record;
    AppendRecord(&record, {header}, padding);
    out_.write(record.data(), std::streamsize(record.size()));
  }
  void FlushChunk() {
    if (chunk_.empty()) return;
    std::string data = chunk_;
    if (lz4_) {
      std::vector<char> compressed(chunk_.size() + chunk_.size() / 8 + 4096);
      unsigned int size = unsigned(compressed.size());
      if (roslz4_buffToBuffCompress(chunk_.data(), unsigned(chunk_.size()), compressed.data(), &size, 6) !=
          ROSLZ4_OK) {
        throw std::runtime_error("MiniBagWriter: lz4 compression failed");
      }
      data.assign(compressed.data(), size);
    }
    ChunkInfo info{uint64_t(out_.tellp()), chunk_start_ns_, chunk_end_ns_, {}};
    std::string records;
    AppendRecord(&records,
                 {Field("op", uint8_t(0x05)), Field("compression", std::string(lz4_ ? "lz4" : "none")),
                  Field("size", uint32_t(chunk_.size()))},
                 data);
    for (const auto& [conn, entries] : chunk_index_) {
      std::string index;
      for (const auto& e : entries)
        index += Raw(uint32_t(e.first / 1000000000)) + Raw(uint32_t(e.first % 1000000000)) + Raw(e.second);
      AppendRecord(&records,
                   {Field("op", uint8_t(0x04)), Field("ver", uint32_t(1)), Field("conn", conn),
                    Field("count", uint32_t(entries.size()))},
                   index);
      info.counts[conn] = uint32_t(entries.size());
    }
    out_.write(records.data(), std::streamsize(records.size()));
    chunks_.push_back(info);
    chunk_.clear();
    chunk_index_.clear();
  }

  std::ofstream out_;
  bool lz4_;
  std::vector<Connection> connections_;
  std::vector<ChunkInfo> chunks_;
  std::string chunk_;
  std::map<uint32_t, std::vector<std::pair<int64_t, uint32_t>>> chunk_index_;
  int64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
};

// The bags, written on first use and removed at exit.
class BenchBags {
 public:
  BenchBags() : dir_(fs::temp_directory_path() / ("forestinv_rosbag_bench_" + std::to_string(::getpid()))) {
    fs::create_directories(dir_);
  }
  ~BenchBags() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const std::string& Get(const std::string& kind) {
    auto it = paths_.find(kind);
    if (it != paths_.end()) return it->second;
    const std::string path = (dir_ / (kind + ".bag")).string();
    if (kind == "truncated") {
      const std::string& full = Get("none");
      fs::copy_file(full, path);
      // Cutting the last 1 % removes the index (and the last chunk).
      fs::resize_file(path, fs::file_size(full) * 99 / 100);
    } else {
      MiniBagWriter bag(path, kind == "lz4");
      const uint32_t imu_conn = bag.AddConnection<sensor_msgs::Imu>("/imu");
      const uint32_t scan_conn = bag.AddConnection<sensor_msgs::PointCloud2>("/os_cloud_node/points");
      sensor_msgs::Imu imu;
      imu.orientation_covariance[0] = -1;
      imu.linear_acceleration.z = 9.81;
      for (int k = 0; k < kScans; ++k) {
        const int64_t stamp_ns = kStartNs + k * kScanPeriodNs;
        for (int j = 0; j < 20; ++j) {
          imu.header.stamp.fromNSec(uint64_t(stamp_ns + j * 5'000'000));
          bag.Write(imu_conn, stamp_ns + j * 5'000'000, imu);
        }
        bag.Write(scan_conn, stamp_ns + kScanPeriodNs, MakeScan(stamp_ns));
      }
      bag.Close();
    }
    return paths_.emplace(kind, path).first->second;
  }

 private:
  fs::path dir_;
  std::map<std::string, std::string> paths_;
};

BenchBags& Bags() {
  static BenchBags bags;
  return bags;
}

void ReadBag(benchmark::State& state, const std::string& kind) {
  const std::string& path = Bags().Get(kind);
  forestinv::config::InputOptions options;
  options.allow_truncated = kind == "truncated";
  uint64_t scans = 0, points = 0;
  for (auto _ : state) {
    auto reader = forestinv::io::OpenSurvey(path, options);
    LogMessage m;
    while (reader->Next(&m)) {
      if (m.kind != LogMessage::Kind::kScan) continue;
      ++scans;
      points += m.scan.cloud.size();
    }
  }
  state.counters["scans/s"] = benchmark::Counter(double(scans), benchmark::Counter::kIsRate);
  state.counters["points/s"] = benchmark::Counter(double(points), benchmark::Counter::kIsRate);
  state.counters["MB"] = double(fs::file_size(path)) / 1e6;
}

void BM_ReadBagUncompressed(benchmark::State& state) { ReadBag(state, "none"); }
void BM_ReadBagLz4(benchmark::State& state) { ReadBag(state, "lz4"); }
void BM_ReadTruncatedBagLinearScan(benchmark::State& state) { ReadBag(state, "truncated"); }

// The decoding alone: one scan, no bag, no copies.
void BM_DecodePointCloud2(benchmark::State& state) {
  const sensor_msgs::PointCloud2 msg = MakeScan(kStartNs);
  forestinv::io::RawPointCloud2 raw;
  raw.stamp_ns = kStartNs;
  raw.height = msg.height;
  raw.width = msg.width;
  raw.point_step = msg.point_step;
  raw.row_step = msg.row_step;
  for (const auto& f : msg.fields) raw.fields.push_back({f.name, f.offset, f.datatype, f.count});
  raw.data = msg.data.data();
  raw.data_size = msg.data.size();
  forestinv::io::PointCloud2DecodeOptions options;
  options.min_range_m = 0.3;
  uint64_t scans = 0, points = 0;
  for (auto _ : state) {
    const auto result = forestinv::io::DecodePointCloud2(raw, options, "bench");
    benchmark::DoNotOptimize(result.scan.cloud.xyz.data());
    ++scans;
    points += result.scan.cloud.size();
  }
  state.counters["scans/s"] = benchmark::Counter(double(scans), benchmark::Counter::kIsRate);
  state.counters["points/s"] = benchmark::Counter(double(points), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_DecodePointCloud2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadBagUncompressed)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ReadBagLz4)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ReadTruncatedBagLinearScan)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
