#include "forestinv/io/ros2_messages.hpp"

#include <cmath>

#include "forestinv/io/cdr.hpp"

namespace forestinv::io {
namespace {

// std_msgs/Header: builtin_interfaces/Time {int32 sec, uint32 nanosec}, string frame_id.
int64_t ReadHeader(CdrReader* r, std::string* frame_id) {
  const int64_t sec = r->Read<int32_t>();
  const int64_t nanosec = r->Read<uint32_t>();
  std::string frame = r->String();
  if (frame_id) *frame_id = std::move(frame);
  return sec * 1'000'000'000 + nanosec;
}

void WriteHeader(CdrWriter* w, int64_t stamp_ns, const std::string& frame_id) {
  // Floor division: a negative stamp keeps nanosec in [0, 1e9).
  int64_t sec = stamp_ns / 1'000'000'000, nanosec = stamp_ns % 1'000'000'000;
  if (nanosec < 0) sec -= 1, nanosec += 1'000'000'000;
  w->Write<int32_t>(int32_t(sec));
  w->Write<uint32_t>(uint32_t(nanosec));
  w->String(frame_id);
}

Eigen::Vector3d ReadVector3(CdrReader* r) {
  const double x = r->Read<double>(), y = r->Read<double>(), z = r->Read<double>();
  return Eigen::Vector3d(x, y, z);
}

void WriteVector3(CdrWriter* w, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) w->Write<double>(v[i]);
}

void WriteZeros(CdrWriter* w, int n) {
  for (int i = 0; i < n; ++i) w->Write<double>(0.0);
}

constexpr const char* kHeaderDefinition =
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "builtin_interfaces/Time stamp\n"
    "string frame_id\n"
    "================================================================================\n"
    "MSG: builtin_interfaces/Time\n"
    "int32 sec\n"
    "uint32 nanosec\n";

}  // namespace

RawPointCloud2 ParsePointCloud2Cdr(const uint8_t* data, size_t size) {
  CdrReader r(data, size);
  RawPointCloud2 c;
  c.stamp_ns = ReadHeader(&r, &c.frame_id);
  c.height = r.Read<uint32_t>();
  c.width = r.Read<uint32_t>();
  const uint32_t n_fields = r.Count();
  if (n_fields > size) throw Error("message cut short (" + std::to_string(n_fields) + " point fields)");
  c.fields.reserve(n_fields);
  for (uint32_t i = 0; i < n_fields; ++i) {
    RawPointField f;
    f.name = r.String();
    f.offset = r.Read<uint32_t>();
    f.datatype = r.Read<uint8_t>();
    f.count = r.Read<uint32_t>();
    c.fields.push_back(std::move(f));
  }
  c.is_bigendian = r.Read<uint8_t>() != 0;
  c.point_step = r.Read<uint32_t>();
  c.row_step = r.Read<uint32_t>();
  const uint32_t data_size = r.Count();
  c.data = r.Bytes(data_size);
  c.data_size = data_size;
  return c;  // is_dense follows; the decoder checks every point anyway
}

ImuSample ParseImuCdr(const uint8_t* data, size_t size) {
  CdrReader r(data, size);
  ImuSample out;
  out.stamp_ns = ReadHeader(&r, nullptr);
  for (int i = 0; i < 4; ++i) out.orientation_xyzw[i] = r.Read<double>();
  double orientation_covariance[9];
  for (double& v : orientation_covariance) v = r.Read<double>();
  out.gyro_rad_s = ReadVector3(&r);
  for (int i = 0; i < 9; ++i) r.Read<double>();
  out.accel_m_s2 = ReadVector3(&r);
  for (int i = 0; i < 9; ++i) r.Read<double>();
  // REP 145: orientation_covariance[0] = -1 means no orientation estimate.
  out.has_orientation = orientation_covariance[0] != -1.0;
  return out;
}

GnssFix ParseNavSatFixCdr(const uint8_t* data, size_t size) {
  CdrReader r(data, size);
  GnssFix out;
  out.stamp_ns = ReadHeader(&r, nullptr);
  out.status = r.Read<int8_t>();  // NavSatStatus {int8 status, uint16 service}
  r.Read<uint16_t>();
  out.latitude_deg = r.Read<double>();
  out.longitude_deg = r.Read<double>();
  out.altitude_m = r.Read<double>();
  double cov[9];
  for (double& v : cov) v = r.Read<double>();
  r.Read<uint8_t>();  // position_covariance_type
  out.position_variance_m2 << cov[0], cov[4], cov[8];
  return out;
}

std::vector<uint8_t> EncodePointCloud2Cdr(const RawPointCloud2& cloud, int64_t header_stamp_ns,
                                          const std::string& frame_id, bool is_dense, bool big_endian) {
  CdrWriter w(big_endian);
  w.bytes().reserve(cloud.data_size + 256);
  WriteHeader(&w, header_stamp_ns, frame_id);
  w.Write<uint32_t>(cloud.height);
  w.Write<uint32_t>(cloud.width);
  w.Write<uint32_t>(uint32_t(cloud.fields.size()));
  for (const auto& f : cloud.fields) {
    w.String(f.name);
    w.Write<uint32_t>(f.offset);
    w.Write<uint8_t>(f.datatype);
    w.Write<uint32_t>(f.count);
  }
  w.Write<uint8_t>(cloud.is_bigendian ? 1 : 0);
  w.Write<uint32_t>(cloud.point_step);
  w.Write<uint32_t>(cloud.row_step);
  w.Write<uint32_t>(uint32_t(cloud.data_size));
  w.Bytes(cloud.data, cloud.data_size);
  w.Write<uint8_t>(is_dense ? 1 : 0);
  return std::move(w.bytes());
}

std::vector<uint8_t> EncodeImuCdr(const ImuSample& sample, double accel_scale, const std::string& frame_id,
                                  bool big_endian) {
  CdrWriter w(big_endian);
  WriteHeader(&w, sample.stamp_ns, frame_id);
  if (sample.has_orientation) {
    for (int i = 0; i < 4; ++i) w.Write<double>(sample.orientation_xyzw[i]);
    WriteZeros(&w, 9);
  } else {
    for (double v : {0.0, 0.0, 0.0, 1.0}) w.Write<double>(v);
    w.Write<double>(-1.0);
    WriteZeros(&w, 8);
  }
  WriteVector3(&w, sample.gyro_rad_s);
  WriteZeros(&w, 9);
  WriteVector3(&w, sample.accel_m_s2 * accel_scale);
  WriteZeros(&w, 9);
  return std::move(w.bytes());
}

std::vector<uint8_t> EncodeNavSatFixCdr(const GnssFix& fix, const std::string& frame_id, bool big_endian) {
  CdrWriter w(big_endian);
  WriteHeader(&w, fix.stamp_ns, frame_id);
  w.Write<int8_t>(int8_t(fix.status));
  w.Write<uint16_t>(1);  // SERVICE_GPS
  w.Write<double>(fix.latitude_deg);
  w.Write<double>(fix.longitude_deg);
  w.Write<double>(fix.altitude_m);
  const Eigen::Vector3d& v = fix.position_variance_m2;
  for (double c : {v.x(), 0.0, 0.0, 0.0, v.y(), 0.0, 0.0, 0.0, v.z()}) w.Write<double>(c);
  w.Write<uint8_t>(v.isZero() ? 0 : 2);  // COVARIANCE_TYPE_UNKNOWN / DIAGONAL_KNOWN
  return std::move(w.bytes());
}

std::string Ros2MessageDefinition(const std::string& type) {
  if (type == kRos2PointCloud2) {
    return std::string(
               "std_msgs/Header header\n"
               "uint32 height\n"
               "uint32 width\n"
               "PointField[] fields\n"
               "bool is_bigendian\n"
               "uint32 point_step\n"
               "uint32 row_step\n"
               "uint8[] data\n"
               "bool is_dense\n") +
           kHeaderDefinition +
           "================================================================================\n"
           "MSG: sensor_msgs/PointField\n"
           "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\n"
           "uint8 INT32=5\nuint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\n"
           "string name\n"
           "uint32 offset\n"
           "uint8 datatype\n"
           "uint32 count\n";
  }
  if (type == kRos2Imu) {
    return std::string(
               "std_msgs/Header header\n"
               "geometry_msgs/Quaternion orientation\n"
               "float64[9] orientation_covariance\n"
               "geometry_msgs/Vector3 angular_velocity\n"
               "float64[9] angular_velocity_covariance\n"
               "geometry_msgs/Vector3 linear_acceleration\n"
               "float64[9] linear_acceleration_covariance\n") +
           kHeaderDefinition +
           "================================================================================\n"
           "MSG: geometry_msgs/Quaternion\n"
           "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
           "================================================================================\n"
           "MSG: geometry_msgs/Vector3\n"
           "float64 x\nfloat64 y\nfloat64 z\n";
  }
  if (type == kRos2NavSatFix) {
    return std::string(
               "std_msgs/Header header\n"
               "NavSatStatus status\n"
               "float64 latitude\n"
               "float64 longitude\n"
               "float64 altitude\n"
               "float64[9] position_covariance\n"
               "uint8 COVARIANCE_TYPE_UNKNOWN=0\n"
               "uint8 COVARIANCE_TYPE_APPROXIMATED=1\n"
               "uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN=2\n"
               "uint8 COVARIANCE_TYPE_KNOWN=3\n"
               "uint8 position_covariance_type\n") +
           kHeaderDefinition +
           "================================================================================\n"
           "MSG: sensor_msgs/NavSatStatus\n"
           "int8 STATUS_NO_FIX=-1\nint8 STATUS_FIX=0\nint8 STATUS_SBAS_FIX=1\nint8 STATUS_GBAS_FIX=2\n"
           "int8 status\n"
           "uint16 SERVICE_GPS=1\nuint16 SERVICE_GLONASS=2\nuint16 SERVICE_COMPASS=4\nuint16 SERVICE_GALILEO=8\n"
           "uint16 service\n";
  }
  return "";
}

}  // namespace forestinv::io
