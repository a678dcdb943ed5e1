#include "support/bag_writer.hpp"

#include <rosbag/bag.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>

namespace forestinv::testing {
namespace {

constexpr double kGravity = 9.80665;
constexpr double kPi = 3.14159265358979323846;

uint32_t CodeSize(uint8_t datatype) {
  static const uint32_t kSizes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  if (datatype < 1 || datatype > 8) throw std::invalid_argument("bad PointField datatype");
  return kSizes[datatype];
}

template <typename T>
void Store(double value, bool big_endian, uint8_t* out) {
  const T v = static_cast<T>(value);
  std::memcpy(out, &v, sizeof(T));
  if (big_endian) std::reverse(out, out + sizeof(T));  // the host is little-endian
}

void StoreValue(uint8_t datatype, double value, bool big_endian, uint8_t* out) {
  switch (datatype) {
    case io::kPfInt8:
      Store<int8_t>(value, big_endian, out);
      break;
    case io::kPfUInt8:
      Store<uint8_t>(value, big_endian, out);
      break;
    case io::kPfInt16:
      Store<int16_t>(value, big_endian, out);
      break;
    case io::kPfUInt16:
      Store<uint16_t>(value, big_endian, out);
      break;
    case io::kPfInt32:
      Store<int32_t>(value, big_endian, out);
      break;
    case io::kPfUInt32:
      Store<uint32_t>(value, big_endian, out);
      break;
    case io::kPfFloat32:
      Store<float>(value, big_endian, out);
      break;
    case io::kPfFloat64:
      Store<double>(value, big_endian, out);
      break;
  }
}

ros::Time RosTime(int64_t ns) {
  ros::Time t;
  t.fromNSec(uint64_t(ns));
  return t;
}

}  // namespace

const char* ConventionName(PointConvention convention) {
  switch (convention) {
    case PointConvention::kVelodyne:
      return "velodyne";
    case PointConvention::kOuster:
      return "ouster";
    case PointConvention::kLivox:
      return "livox";
    case PointConvention::kHesai:
      return "hesai";
    case PointConvention::kNoTime:
      return "none";
  }
  return "?";
}

void SyntheticCloud::AddField(const std::string& name, uint8_t datatype, std::vector<double> field_values) {
  names.push_back(name);
  datatypes.push_back(datatype);
  values.push_back(std::move(field_values));
}

std::vector<double>& SyntheticCloud::Values(const std::string& name) {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return values[i];
  }
  throw std::invalid_argument("SyntheticCloud has no field " + name);
}

io::RawPointCloud2 SyntheticCloud::Pack(std::vector<uint8_t>* storage) const {
  io::RawPointCloud2 raw;
  raw.stamp_ns = stamp_ns;
  raw.frame_id = frame_id;
  raw.is_bigendian = big_endian;
  uint32_t offset = 0, align = 1;
  for (size_t f = 0; f < names.size(); ++f) {
    const uint32_t size = CodeSize(datatypes[f]);
    offset = (offset + size - 1) / size * size;
    raw.fields.push_back({names[f], offset, datatypes[f], 1});
    offset += size;
    align = std::max(align, size);
  }
  raw.point_step = (offset + align - 1) / align * align;
  raw.height = height;
  raw.width = uint32_t(size() / height);
  raw.row_step = raw.width * raw.point_step + row_padding_bytes;
  storage->assign(size_t(raw.row_step) * raw.height, 0xAB);  // padding bytes are not zero on purpose
  for (size_t i = 0; i < size(); ++i) {
    uint8_t* point = storage->data() + (i / raw.width) * raw.row_step + (i % raw.width) * raw.point_step;
    for (size_t f = 0; f < names.size(); ++f) {
      StoreValue(datatypes[f], values[f][i], big_endian, point + raw.fields[f].offset);
    }
  }
  raw.data = storage->data();
  raw.data_size = storage->size();
  return raw;
}

SyntheticCloud MakeSweep(PointConvention convention, int64_t stamp_ns, size_t num_points, double sweep_s) {
  SyntheticCloud c;
  c.stamp_ns = stamp_ns;
  std::vector<double> x(num_points), y(num_points), z(num_points), intensity(num_points), ring(num_points);
  c.sweep_time_s.resize(num_points);
  for (size_t i = 0; i < num_points; ++i) {
    const double azimuth = 2 * kPi * double(i) / double(num_points);
    const double elevation = (double(i % 16) - 7.5) * 2.0 * kPi / 180.0;
    const double range = 2.0 + 18.0 * double((i * 7919) % 1000) / 1000.0;
    x[i] = range * std::cos(elevation) * std::cos(azimuth);
    y[i] = range * std::cos(elevation) * std::sin(azimuth);
    z[i] = range * std::sin(elevation);
    intensity[i] = double(i % 256);
    ring[i] = double(i % 16);
    c.sweep_time_s[i] = sweep_s * double(i) / double(num_points);
  }
  c.AddField("x", io::kPfFloat32, x);
  c.AddField("y", io::kPfFloat32, y);
  c.AddField("z", io::kPfFloat32, z);
  c.AddField("intensity", io::kPfFloat32, intensity);
  std::vector<double> time(num_points);
  switch (convention) {
    case PointConvention::kVelodyne:
      c.AddField("ring", io::kPfUInt16, ring);
      c.AddField("time", io::kPfFloat32, c.sweep_time_s);
      break;
    case PointConvention::kOuster:
      for (size_t i = 0; i < num_points; ++i) {
        time[i] = std::round(c.sweep_time_s[i] * 1e9);
        c.sweep_time_s[i] = time[i] * 1e-9;
      }
      c.AddField("t", io::kPfUInt32, time);
      c.AddField("reflectivity", io::kPfUInt16, std::vector<double>(num_points, 42));
      c.AddField("ring", io::kPfUInt16, ring);
      c.AddField("ambient", io::kPfUInt16, std::vector<double>(num_points, 7));
      break;
    case PointConvention::kLivox: {
      std::vector<double> line(num_points), tag(num_points, 0x10);
      for (size_t i = 0; i < num_points; ++i) {
        line[i] = double(i % 4);
        time[i] = double(stamp_ns) + c.sweep_time_s[i] * 1e9;
      }
      c.AddField("tag", io::kPfUInt8, tag);
      c.AddField("line", io::kPfUInt8, line);
      c.AddField("timestamp", io::kPfFloat64, time);
      break;
    }
    case PointConvention::kHesai:
      for (size_t i = 0; i < num_points; ++i) time[i] = double(stamp_ns) * 1e-9 + c.sweep_time_s[i];
      c.AddField("ring", io::kPfUInt16, ring);
      c.AddField("timestamp", io::kPfFloat64, time);
      break;
    case PointConvention::kNoTime:
      break;
  }
  return c;
}

struct BagWriter::Impl {
  rosbag::Bag bag;
};

BagWriter::BagWriter(const std::string& path, BagCompression compression) : impl_(std::make_unique<Impl>()) {
  impl_->bag.open(path, rosbag::bagmode::Write);
  impl_->bag.setCompression(compression == BagCompression::kBz2   ? rosbag::compression::BZ2
                            : compression == BagCompression::kLz4 ? rosbag::compression::LZ4
                                                                  : rosbag::compression::Uncompressed);
  // Small chunks, so that even short test bags have several and truncation
  // tests can cut between and inside them.
  impl_->bag.setChunkThreshold(64 * 1024);
}

BagWriter::~BagWriter() { Close(); }

void BagWriter::Close() {
  if (impl_->bag.isOpen()) impl_->bag.close();
}

void BagWriter::WriteCloud(const std::string& topic, int64_t receive_ns, const SyntheticCloud& cloud) {
  std::vector<uint8_t> storage;
  const io::RawPointCloud2 raw = cloud.Pack(&storage);
  sensor_msgs::PointCloud2 msg;
  msg.header.stamp = RosTime(cloud.stamp_ns);
  msg.header.frame_id = cloud.frame_id;
  msg.height = raw.height;
  msg.width = raw.width;
  for (const auto& f : raw.fields) {
    sensor_msgs::PointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = f.datatype;
    pf.count = f.count;
    msg.fields.push_back(pf);
  }
  msg.is_bigendian = raw.is_bigendian;
  msg.point_step = raw.point_step;
  msg.row_step = raw.row_step;
  msg.data = std::move(storage);
  msg.is_dense = false;
  impl_->bag.write(topic, RosTime(receive_ns), msg);
}

void BagWriter::WriteImu(const std::string& topic, int64_t receive_ns, int64_t stamp_ns,
                         const Eigen::Vector3d& accel, const Eigen::Vector3d& gyro_rad_s) {
  sensor_msgs::Imu msg;
  msg.header.stamp = RosTime(stamp_ns);
  msg.header.frame_id = "imu";
  msg.orientation.w = 1.0;
  msg.orientation_covariance[0] = -1.0;  // no orientation estimate (REP 145)
  msg.angular_velocity.x = gyro_rad_s.x();
  msg.angular_velocity.y = gyro_rad_s.y();
  msg.angular_velocity.z = gyro_rad_s.z();
  msg.linear_acceleration.x = accel.x();
  msg.linear_acceleration.y = accel.y();
  msg.linear_acceleration.z = accel.z();
  impl_->bag.write(topic, RosTime(receive_ns), msg);
}

void BagWriter::WriteFix(const std::string& topic, int64_t receive_ns, int64_t stamp_ns, double latitude_deg,
                         double longitude_deg, double altitude_m, int status) {
  sensor_msgs::NavSatFix msg;
  msg.header.stamp = RosTime(stamp_ns);
  msg.header.frame_id = "gnss";
  msg.status.status = int8_t(status);
  msg.latitude = latitude_deg;
  msg.longitude = longitude_deg;
  msg.altitude = altitude_m;
  msg.position_covariance[0] = msg.position_covariance[4] = 0.04;
  msg.position_covariance[8] = 0.09;
  msg.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
  impl_->bag.write(topic, RosTime(receive_ns), msg);
}

SurveyCounts WriteSurveyBag(const std::string& path, const SurveySpec& spec) {
  // Messages are generated per sensor, then written in receive-time order, as a recorder would.
  std::vector<std::pair<int64_t, std::function<void(BagWriter&)>>> events;
  SurveyCounts counts;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (spec.lidar_rate_hz > 0) {
    const int64_t period_ns = std::llround(1e9 / spec.lidar_rate_hz);
    const double sweep_s = std::min(0.1, 1.0 / spec.lidar_rate_hz);
    const int n = int(spec.duration_s * spec.lidar_rate_hz);
    int64_t previous_ns = 0;
    for (int k = 0; k < n; ++k) {
      int64_t stamp_ns = spec.start_ns + k * period_ns;
      if (k == spec.backwards_scan) stamp_ns = previous_ns - period_ns / 2;
      previous_ns = stamp_ns;
      SyntheticCloud cloud = MakeSweep(spec.convention, stamp_ns, spec.points_per_scan, sweep_s);
      cloud.big_endian = spec.big_endian;
      auto& x = cloud.Values("x");
      auto& y = cloud.Values("y");
      auto& z = cloud.Values("z");
      for (size_t i = 0; i < cloud.size(); ++i) {
        const bool is_nan = k == spec.empty_scan || i < spec.nan_points_per_scan;
        const bool is_near = !is_nan && i < spec.nan_points_per_scan + spec.near_points_per_scan;
        const double scale = is_near ? 0.1 / std::sqrt(x[i] * x[i] + y[i] * y[i] + z[i] * z[i]) : 1.0;
        x[i] = is_nan ? nan : x[i] * scale;
        y[i] = is_nan ? nan : y[i] * scale;
        z[i] = is_nan ? nan : z[i] * scale;
      }
      if (spec.no_xyz) cloud.names[0] = "a", cloud.names[1] = "b", cloud.names[2] = "c";
      // A driver publishes a sweep when it ends, a little after its stamp.
      const int64_t receive_ns = spec.start_ns + k * period_ns + std::llround(sweep_s * 1e9) + 1'000'000;
      events.emplace_back(receive_ns, [cloud, &spec, receive_ns](BagWriter& w) {
        w.WriteCloud(spec.lidar_topic, receive_ns, cloud);
      });
      ++counts.scans;
    }
  }
  if (spec.imu_rate_hz > 0) {
    const int n = int(spec.duration_s * spec.imu_rate_hz);
    const double unit = spec.imu_in_g ? 1.0 / kGravity : 1.0;
    for (int j = 0; j < n; ++j) {
      const double t_s = j / spec.imu_rate_hz;
      if (t_s >= spec.imu_gap_start_s && t_s < spec.imu_gap_start_s + spec.imu_gap_length_s) continue;
      const int64_t stamp_ns = spec.start_ns + std::llround(t_s * 1e9);
      // Still, with a little vibration: |accel| stays within 0.1 % of g.
      const Eigen::Vector3d accel =
          Eigen::Vector3d(0.05 * std::sin(7.0 * t_s), 0.05 * std::cos(5.0 * t_s), kGravity) * unit;
      const Eigen::Vector3d gyro(0.001, -0.002, 0.0005);
      events.emplace_back(stamp_ns, [accel, gyro, &spec, stamp_ns](BagWriter& w) {
        w.WriteImu(spec.imu_topic, stamp_ns, stamp_ns, accel, gyro);
      });
      ++counts.imu;
    }
  }
  if (spec.gnss_rate_hz > 0) {
    const int n = int(spec.duration_s * spec.gnss_rate_hz);
    for (int j = 0; j < n; ++j) {
      const int64_t stamp_ns = spec.start_ns + std::llround(j / spec.gnss_rate_hz * 1e9);
      const double lat = 60.1699 + 1e-6 * j;
      events.emplace_back(stamp_ns, [lat, &spec, stamp_ns](BagWriter& w) {
        w.WriteFix(spec.gnss_topic, stamp_ns, stamp_ns, lat, 24.9384, 20.0);
      });
      ++counts.gnss;
    }
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  BagWriter writer(path, spec.compression);
  for (auto& e : events) e.second(writer);
  writer.Close();
  return counts;
}

void TruncateFile(const std::string& path, uint64_t size_bytes) {
  std::filesystem::resize_file(path, size_bytes);
}

void CopyTruncated(const std::string& from, const std::string& to, uint64_t size_bytes) {
  std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
  // The source may be read-only (the shared data); the copy must be writable.
  std::filesystem::permissions(to, std::filesystem::perms::owner_write, std::filesystem::perm_options::add);
  TruncateFile(to, size_bytes);
}

}  // namespace forestinv::testing
