#pragma once
// Writes ROS 1 bags (through rosbag::Bag) with synthetic PointCloud2 scans in
// each driver's convention, Imu and NavSatFix messages, and the faults the
// reader must catch: backwards stamps, IMU gaps, NaN points, empty scans,
// clouds without x/y/z. Used by the io tests and by end-to-end tests. The
// header is ROS-free; the truth a test checks against is in SyntheticCloud.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "forestinv/io/pointcloud2_decode.hpp"

namespace forestinv::testing {

enum class BagCompression { kNone, kBz2, kLz4 };
enum class PointConvention { kVelodyne, kOuster, kLivox, kHesai, kNoTime };

const char* ConventionName(PointConvention convention);  // "velodyne", ..., "none"

// A cloud described field by field; Pack() lays it out like sensor_msgs/PointCloud2.
struct SyntheticCloud {
  int64_t stamp_ns = 0;
  std::string frame_id = "lidar";
  std::vector<std::string> names;
  std::vector<uint8_t> datatypes;           // io::PointFieldCode per field
  std::vector<std::vector<double>> values;  // values[field][point]
  bool big_endian = false;
  uint32_t height = 1;             // rows; width = size() / height
  uint32_t row_padding_bytes = 0;  // added to row_step after each row
  // Truth: each point's time after the header stamp (s), whatever the storage.
  std::vector<double> sweep_time_s;

  size_t size() const { return values.empty() ? 0 : values.front().size(); }
  void AddField(const std::string& name, uint8_t datatype, std::vector<double> field_values);
  std::vector<double>& Values(const std::string& name);  // throws if absent
  // Serialises the points into `storage` (fields aligned to their size) and
  // returns the layout pointing into it.
  io::RawPointCloud2 Pack(std::vector<uint8_t>* storage) const;
};

// One sweep of `num_points` points 2-20 m away, with the fields, types and
// time storage of `convention`: Velodyne `time` float32 s relative, Ouster `t`
// uint32 ns relative, Livox `timestamp` float64 absolute ns with `line`/`tag`,
// Hesai `timestamp` float64 absolute s. Points are evenly spread over
// [0, sweep_s) after the stamp; `ring` is point % 16 (Livox `line`: point % 4).
SyntheticCloud MakeSweep(PointConvention convention, int64_t stamp_ns, size_t num_points,
                         double sweep_s = 0.1);

class BagWriter {
 public:
  BagWriter(const std::string& path, BagCompression compression);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // receive_ns: the time the bag records (rosbag's message time).
  void WriteCloud(const std::string& topic, int64_t receive_ns, const SyntheticCloud& cloud);
  void WriteImu(const std::string& topic, int64_t receive_ns, int64_t stamp_ns, const Eigen::Vector3d& accel,
                const Eigen::Vector3d& gyro_rad_s);
  void WriteFix(const std::string& topic, int64_t receive_ns, int64_t stamp_ns, double latitude_deg,
                double longitude_deg, double altitude_m, int status = 0);
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A short synthetic survey: a still platform, scans, IMU and GNSS, optional faults.
struct SurveySpec {
  BagCompression compression = BagCompression::kLz4;
  PointConvention convention = PointConvention::kOuster;
  int64_t start_ns = 1'700'000'000'000'000'000;
  double duration_s = 2.0;
  std::string lidar_topic = "/points", imu_topic = "/imu", gnss_topic = "/fix";
  double lidar_rate_hz = 10;  // 0: no scans
  size_t points_per_scan = 500;
  double imu_rate_hz = 200;  // 0: no IMU
  bool imu_in_g = false;     // acceleration written in g instead of m/s²
  double gnss_rate_hz = 1;   // 0: no GNSS
  // Faults.
  double imu_gap_start_s = -1;  // IMU samples in [start, start + length) are left out
  double imu_gap_length_s = 0;
  int backwards_scan = -1;          // this scan's stamp is half a period before the previous one
  int empty_scan = -1;              // this scan has only NaN points
  size_t nan_points_per_scan = 0;   // the first points of every scan are NaN
  size_t near_points_per_scan = 0;  // the next ones are 0.1 m from the sensor
  bool no_xyz = false;              // scans carry fields a, b, c instead of x, y, z
  bool big_endian = false;
};

// Counts of what WriteSurveyBag wrote.
struct SurveyCounts {
  size_t scans = 0, imu = 0, gnss = 0;
};
SurveyCounts WriteSurveyBag(const std::string& path, const SurveySpec& spec);

// Cuts the file at byte `size_bytes` (as an interrupted copy or recording does).
void TruncateFile(const std::string& path, uint64_t size_bytes);
// Copies `from` to `to`, keeping only the first `size_bytes`.
void CopyTruncated(const std::string& from, const std::string& to, uint64_t size_bytes);

}  // namespace forestinv::testing
