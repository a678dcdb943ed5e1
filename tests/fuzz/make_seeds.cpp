// forestinv_fuzz_seeds OUT_DIR: the seed corpora, written by forestinv's own
// writers (tiny on purpose: libFuzzer mutates small inputs much faster):
// OUT_DIR/<target>/<name> for every target in fuzz_targets.hpp.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/io/las.hpp"
#include "forestinv/io/mcap_writer.hpp"
#include "forestinv/io/pcd.hpp"
#include "forestinv/io/ply.hpp"
#include "forestinv/io/ros2_messages.hpp"
#include "forestinv/io/ros2_metadata.hpp"
#include "forestinv/io/ros2_writer.hpp"
#include "support/bag_writer.hpp"

namespace fs = std::filesystem;
using namespace forestinv;

namespace {

std::vector<uint8_t> Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

void Put(const fs::path& path, const std::vector<uint8_t>& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// Raw message bytes with the selector byte the message targets expect first.
std::vector<uint8_t> Tagged(uint8_t tag, const uint8_t* data, size_t size) {
  std::vector<uint8_t> out{tag};
  out.insert(out.end(), data, data + size);
  return out;
}

testing::SurveySpec TinySurvey(testing::BagCompression compression, testing::PointConvention convention) {
  testing::SurveySpec spec;
  spec.compression = compression;
  spec.convention = convention;
  spec.duration_s = 0.25;
  spec.points_per_scan = 12;
  spec.imu_rate_hz = 40;
  spec.gnss_rate_hz = 4;
  return spec;
}

PointCloud TinyCloud() {
  PointCloud cloud;
  for (int i = 0; i < 6; ++i) cloud.xyz.emplace_back(1.0 + i, 2.0 - 0.5 * i, 0.25 * i);
  auto& intensity = cloud.AddField("intensity", FieldType::kUInt16);
  auto& cls = cloud.AddField("classification", FieldType::kUInt8);
  auto& tree = cloud.AddField("tree_id", FieldType::kInt32);
  for (size_t i = 0; i < cloud.size(); ++i) {
    intensity[i] = double(100 * i);
    cls[i] = double(i % 3);
    tree[i] = double(i) - 1;
  }
  return cloud;
}

void Ros1(const fs::path& out, const fs::path& tmp) {
  using testing::BagCompression;
  using testing::PointConvention;
  int k = 0;
  for (auto compression : {BagCompression::kNone, BagCompression::kLz4, BagCompression::kBz2}) {
    for (auto convention : {PointConvention::kOuster, PointConvention::kLivox}) {
      const fs::path bag = tmp / ("s" + std::to_string(k) + ".bag");
      testing::WriteSurveyBag(bag.string(), TinySurvey(compression, convention));
      const std::vector<uint8_t> bytes = Slurp(bag);
      const std::string name = "survey" + std::to_string(k++) + ".bag";
      Put(out / "rosbag_scanner" / name, bytes);
      Put(out / "rosbag_reader" / name, bytes);
      // A bag cut short, as a killed recorder leaves it (no index).
      Put(out / "rosbag_scanner" / ("cut_" + name), {bytes.begin(), bytes.begin() + long(bytes.size() * 2 / 3)});
      Put(out / "rosbag_reader" / ("cut_" + name), {bytes.begin(), bytes.begin() + long(bytes.size() * 2 / 3)});
    }
  }
  // ROS 1 serialized messages: a PointCloud2 per convention, an Imu, a NavSatFix.
  int m = 0;
  for (auto convention : {PointConvention::kVelodyne, PointConvention::kOuster, PointConvention::kLivox,
                          PointConvention::kHesai}) {
    const testing::SyntheticCloud sweep = testing::MakeSweep(convention, 1'700'000'000'000'000'000, 8);
    std::vector<uint8_t> storage;
    const io::RawPointCloud2 raw = sweep.Pack(&storage);
    // ROS 1 PointCloud2: header (seq, stamp, frame_id), height, width, fields,
    // is_bigendian, point_step, row_step, data, is_dense.
    std::vector<uint8_t> b;
    auto u32 = [&](uint32_t v) { b.insert(b.end(), reinterpret_cast<uint8_t*>(&v), reinterpret_cast<uint8_t*>(&v) + 4); };
    auto str = [&](const std::string& s) {
      u32(uint32_t(s.size()));
      b.insert(b.end(), s.begin(), s.end());
    };
    u32(0);
    u32(1'700'000'000);
    u32(0);
    str(raw.frame_id);
    u32(raw.height);
    u32(raw.width);
    u32(uint32_t(raw.fields.size()));
    for (const auto& f : raw.fields) {
      str(f.name);
      u32(f.offset);
      b.push_back(f.datatype);
      u32(f.count);
    }
    b.push_back(raw.is_bigendian);
    u32(raw.point_step);
    u32(raw.row_step);
    u32(uint32_t(raw.data_size));
    b.insert(b.end(), raw.data, raw.data + raw.data_size);
    b.push_back(1);
    Put(out / "ros1_messages" / ("cloud" + std::to_string(m++)), Tagged(0, b.data(), b.size()));
    // The same layout for the layout target: its header bytes, then the data.
    std::vector<uint8_t> l(8, 0);
    l.push_back(uint8_t(raw.height));
    l.push_back(uint8_t(raw.width & 0xff));
    l.push_back(uint8_t(raw.width >> 8));
    l.push_back(uint8_t(raw.point_step));
    l.push_back(uint8_t(raw.row_step & 0xff));
    l.push_back(uint8_t(raw.row_step >> 8));
    l.push_back(0);
    l.push_back(0);
    l.push_back(uint8_t(raw.fields.size()));
    static const std::vector<std::string> kNames = {"x", "y", "z", "intensity", "t", "time", "timestamp", "ring",
                                                    "line", "tag", "reflectivity", "offset_time"};
    for (const auto& f : raw.fields) {
      const auto it = std::find(kNames.begin(), kNames.end(), f.name);
      l.push_back(uint8_t(it == kNames.end() ? 3 : it - kNames.begin()));
      l.push_back(uint8_t(f.offset));
      l.push_back(f.datatype);
      l.push_back(uint8_t(f.count));
    }
    l.insert(l.end(), raw.data, raw.data + raw.data_size);
    Put(out / "pointcloud2_layout" / ("layout" + std::to_string(m)), l);
    // CDR.
    const std::vector<uint8_t> cdr = io::EncodePointCloud2Cdr(raw, sweep.stamp_ns, "lidar", true, m % 2 == 0);
    Put(out / "cdr_messages" / ("cloud" + std::to_string(m)), Tagged(0, cdr.data(), cdr.size()));
  }
  ImuSample imu;
  imu.stamp_ns = 1'700'000'000'000'000'000;
  imu.accel_m_s2 = {0.1, 0.2, 9.81};
  imu.gyro_rad_s = {0.01, 0.02, 0.03};
  imu.has_orientation = true;
  const auto imu_cdr = io::EncodeImuCdr(imu, 1.0, "imu");
  Put(out / "cdr_messages" / "imu", Tagged(1, imu_cdr.data(), imu_cdr.size()));
  GnssFix fix;
  fix.latitude_deg = 60.1;
  fix.longitude_deg = 24.9;
  const auto fix_cdr = io::EncodeNavSatFixCdr(fix, "gnss", true);
  Put(out / "cdr_messages" / "fix", Tagged(2, fix_cdr.data(), fix_cdr.size()));
}

void Ros2(const fs::path& out, const fs::path& tmp) {
  // ROS 2 bags from a ROS 1 one, the way `simulate --format` does.
  const fs::path bag = tmp / "ros2src.bag";
  testing::WriteSurveyBag(bag.string(), TinySurvey(testing::BagCompression::kNone, testing::PointConvention::kOuster));
  int k = 0;
  for (const std::string compression : {"", "zstd", "lz4"}) {
    for (bool summary : {true, false}) {
      io::Ros2WriterOptions o;
      o.mcap_compression = compression;
      o.mcap_summary = summary;
      o.mcap_chunk_size_bytes = 2048;
      const fs::path folder = tmp / ("mcap" + std::to_string(k));
      io::ConvertRosbagToRos2(bag.string(), folder.string(), o);
      for (const auto& f : fs::directory_iterator(folder)) {
        if (f.path().extension() == ".mcap") Put(out / "mcap" / ("bag" + std::to_string(k) + ".mcap"), Slurp(f.path()));
        if (f.path().filename() == "metadata.yaml") {
          Put(out / "ros2_metadata" / ("metadata" + std::to_string(k) + ".yaml"), Slurp(f.path()));
        }
      }
      ++k;
    }
  }
  io::Ros2WriterOptions o;
  o.storage = io::Ros2Storage::kSqlite3;
  const fs::path folder = tmp / "db3";
  io::ConvertRosbagToRos2(bag.string(), folder.string(), o);
  for (const auto& f : fs::directory_iterator(folder)) {
    if (f.path().extension() == ".db3") Put(out / "db3" / "bag.db3", Slurp(f.path()));
    if (f.path().filename() == "metadata.yaml") Put(out / "ros2_metadata" / "metadata_db3.yaml", Slurp(f.path()));
  }
}

void Clouds(const fs::path& out, const fs::path& tmp) {
  const PointCloud cloud = TinyCloud();
  io::WriteLas((tmp / "c.las").string(), cloud);
  Put(out / "las" / "cloud.las", Slurp(tmp / "c.las"));
  io::WriteLas((tmp / "w.las").string(), cloud, "LOCAL_CS[\"fuzz\"]");
  Put(out / "las" / "cloud_wkt.las", Slurp(tmp / "w.las"));
  io::WritePcd((tmp / "c.pcd").string(), cloud);
  Put(out / "pcd" / "cloud.pcd", Slurp(tmp / "c.pcd"));
  const std::string ascii_pcd =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\n"
      "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3 4.2e-38\n4 5 6 0\n";
  Put(out / "pcd" / "ascii.pcd", {ascii_pcd.begin(), ascii_pcd.end()});
  int k = 0;
  for (auto encoding : {io::PlyEncoding::kAscii, io::PlyEncoding::kBinaryLittleEndian, io::PlyEncoding::kBinaryBigEndian}) {
    const fs::path p = tmp / ("c" + std::to_string(k) + ".ply");
    io::WritePly(p.string(), cloud, encoding);
    Put(out / "ply" / ("cloud" + std::to_string(k++) + ".ply"), Slurp(p));
  }
}

void Configs(const fs::path& out) {
  const fs::path configs = fs::path(FORESTINV_SOURCE_DIR) / "configs";
  for (const auto& f : fs::recursive_directory_iterator(configs)) {
    if (f.path().extension() == ".json") Put(out / "config" / f.path().filename(), Slurp(f.path()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: forestinv_fuzz_seeds OUT_DIR\n";
    return 2;
  }
  try {
    const fs::path out = argv[1];
    const fs::path tmp = out / ".tmp";
    fs::create_directories(tmp);
    Ros1(out, tmp);
    Ros2(out, tmp);
    Clouds(out, tmp);
    Configs(out);
    fs::remove_all(tmp);
  } catch (const std::exception& e) {
    std::cerr << "forestinv_fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
