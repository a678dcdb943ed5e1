#include "forestinv/io/rosbag_writer.hpp"

#include <rosbag/bag.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <boost/make_shared.hpp>
#include <cmath>
#include <map>

#include "forestinv/core/error.hpp"

namespace forestinv::io {
namespace {

// The node name a recording would show as the publisher.
constexpr const char* kCallerId = "/forestinv";
// ros::Time keeps unsigned 32-bit seconds: stamps from 1970 to 2106.
constexpr int64_t kMaxRosTimeNs = int64_t(0xFFFFFFFFLL) * 1'000'000'000 + 999'999'999;

rosbag::CompressionType RosCompression(BagCompression compression) {
  switch (compression) {
    case BagCompression::kBz2:
      return rosbag::compression::BZ2;
    case BagCompression::kLz4:
      return rosbag::compression::LZ4;
    case BagCompression::kNone:
      break;
  }
  return rosbag::compression::Uncompressed;
}

}  // namespace

const char* BagCompressionName(BagCompression compression) {
  switch (compression) {
    case BagCompression::kNone:
      return "none";
    case BagCompression::kBz2:
      return "bz2";
    case BagCompression::kLz4:
      return "lz4";
  }
  return "?";
}

BagCompression ParseBagCompression(const std::string& name) {
  for (const BagCompression c : {BagCompression::kNone, BagCompression::kBz2, BagCompression::kLz4}) {
    if (name == BagCompressionName(c)) return c;
  }
  throw Error("unknown bag compression \"" + name + "\" (expected none, bz2 or lz4)");
}

struct RosbagWriter::Impl {
  std::string path;
  rosbag::Bag bag;
  bool open = false;
  uint64_t messages = 0;
  // One connection header per topic, as `rosbag record` stores it (rosbag's
  // own default lacks topic, callerid and latching). rosbag would give a topic
  // written with two types two connections, which readers (ours included)
  // take for one: a second type is refused instead.
  std::map<std::string, boost::shared_ptr<ros::M_string>> connection_headers;

  std::string Where(const std::string& topic) const { return path + ": " + topic; }

  ros::Time RosTime(int64_t ns, const std::string& topic, const char* what) const {
    if (ns < 0 || ns > kMaxRosTimeNs) {
      throw Error(Where(topic) + ": " + what + " " + std::to_string(ns) +
                  " ns is outside ROS time (0 to 2106)");
    }
    ros::Time t;
    t.fromNSec(uint64_t(ns));
    return t;
  }

  template <class Message>
  void Write(const std::string& topic, int64_t receive_ns, const Message& message) {
    if (!open) throw Error(Where(topic) + ": bag already closed");
    if (topic.empty()) throw Error(path + ": cannot write a message without a topic");
    // rosbag refuses record times before ros::TIME_MIN (1 ns).
    if (receive_ns <= 0) {
      throw Error(Where(topic) + ": receive time " + std::to_string(receive_ns) + " ns must be positive");
    }
    const std::string type = ros::message_traits::DataType<Message>::value();
    auto& header = connection_headers[topic];
    if (!header) {
      header = boost::make_shared<ros::M_string>();
      (*header)["topic"] = topic;
      (*header)["type"] = type;
      (*header)["md5sum"] = ros::message_traits::MD5Sum<Message>::value();
      (*header)["message_definition"] = ros::message_traits::Definition<Message>::value();
      (*header)["callerid"] = kCallerId;
      (*header)["latching"] = "0";
    } else if (header->at("type") != type) {
      throw Error(Where(topic) + ": topic already holds " + header->at("type") + ", cannot also write " +
                  type);
    }
    const ros::Time receive = RosTime(receive_ns, topic, "receive time");
    try {
      bag.write(topic, receive, message, header);
    } catch (const std::exception& e) {
      throw Error(Where(topic) + ": writing a " + type + " failed: " + e.what());
    }
    ++messages;
  }

  void WriteCloud(const std::string& topic, int64_t receive_ns, const RawPointCloud2& cloud,
                  int64_t header_stamp_ns, const std::string& frame_id, bool is_dense) {
    const uint64_t needed = uint64_t(cloud.height) * cloud.row_step;
    if (cloud.data_size < needed || (cloud.data_size > 0 && cloud.data == nullptr)) {
      throw Error(Where(topic) + ": PointCloud2 of " + std::to_string(cloud.height) + " rows of " +
                  std::to_string(cloud.row_step) + " bytes has only " + std::to_string(cloud.data_size) +
                  " bytes of data");
    }
    sensor_msgs::PointCloud2 msg;
    msg.header.stamp = RosTime(header_stamp_ns, topic, "header stamp");
    msg.header.frame_id = frame_id;
    msg.height = cloud.height;
    msg.width = cloud.width;
    msg.fields.reserve(cloud.fields.size());
    for (const auto& f : cloud.fields) {
      sensor_msgs::PointField field;
      field.name = f.name;
      field.offset = f.offset;
      field.datatype = f.datatype;
      field.count = f.count;
      msg.fields.push_back(field);
    }
    msg.is_bigendian = cloud.is_bigendian;
    msg.point_step = cloud.point_step;
    msg.row_step = cloud.row_step;
    msg.data.assign(cloud.data, cloud.data + needed);
    msg.is_dense = is_dense;
    Write(topic, receive_ns, msg);
  }
};

RosbagWriter::RosbagWriter(const std::string& path, BagCompression compression)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  try {
    impl_->bag.open(path, rosbag::bagmode::Write);
    impl_->bag.setCompression(RosCompression(compression));
  } catch (const std::exception& e) {
    throw Error(path + ": cannot create a ROS bag (" + e.what() + ")");
  }
  impl_->open = true;
}

RosbagWriter::~RosbagWriter() {
  try {
    Close();
  } catch (...) {
    // A destructor must not throw; Close() is how a caller learns of the failure.
  }
}

void RosbagWriter::WritePointCloud2(const std::string& topic, int64_t receive_ns, const RawPointCloud2& cloud,
                                    int64_t header_stamp_ns, const std::string& frame_id) {
  // Without the encoder's knowledge, claim nothing: is_dense false only asks
  // readers to check for invalid points.
  impl_->WriteCloud(topic, receive_ns, cloud, header_stamp_ns, frame_id, false);
}

void RosbagWriter::WritePointCloud2(const std::string& topic, int64_t receive_ns, const EncodedCloud& cloud,
                                    int64_t header_stamp_ns, const std::string& frame_id) {
  impl_->WriteCloud(topic, receive_ns, cloud.View(), header_stamp_ns, frame_id, cloud.is_dense);
}

void RosbagWriter::WriteImu(const std::string& topic, int64_t receive_ns, const ImuSample& sample,
                            double accel_scale, const std::string& frame_id) {
  if (!(std::isfinite(accel_scale) && accel_scale > 0)) {
    throw Error(impl_->Where(topic) + ": accel_scale must be positive (got " + std::to_string(accel_scale) +
                ")");
  }
  sensor_msgs::Imu msg;
  msg.header.stamp = impl_->RosTime(sample.stamp_ns, topic, "header stamp");
  msg.header.frame_id = frame_id;
  if (sample.has_orientation) {
    msg.orientation.x = sample.orientation_xyzw.x();
    msg.orientation.y = sample.orientation_xyzw.y();
    msg.orientation.z = sample.orientation_xyzw.z();
    msg.orientation.w = sample.orientation_xyzw.w();
  } else {
    msg.orientation.w = 1.0;
    msg.orientation_covariance[0] = -1.0;
  }
  // Covariances stay zero: "unknown" in sensor_msgs/Imu.
  msg.angular_velocity.x = sample.gyro_rad_s.x();
  msg.angular_velocity.y = sample.gyro_rad_s.y();
  msg.angular_velocity.z = sample.gyro_rad_s.z();
  const Eigen::Vector3d accel = sample.accel_m_s2 * accel_scale;
  msg.linear_acceleration.x = accel.x();
  msg.linear_acceleration.y = accel.y();
  msg.linear_acceleration.z = accel.z();
  impl_->Write(topic, receive_ns, msg);
}

void RosbagWriter::WriteNavSatFix(const std::string& topic, int64_t receive_ns, const GnssFix& fix,
                                  const std::string& frame_id) {
  sensor_msgs::NavSatFix msg;
  msg.header.stamp = impl_->RosTime(fix.stamp_ns, topic, "header stamp");
  msg.header.frame_id = frame_id;
  msg.status.status = int8_t(fix.status);
  msg.status.service = sensor_msgs::NavSatStatus::SERVICE_GPS;
  msg.latitude = fix.latitude_deg;
  msg.longitude = fix.longitude_deg;
  msg.altitude = fix.altitude_m;
  msg.position_covariance[0] = fix.position_variance_m2.x();
  msg.position_covariance[4] = fix.position_variance_m2.y();
  msg.position_covariance[8] = fix.position_variance_m2.z();
  msg.position_covariance_type = fix.position_variance_m2.isZero()
                                     ? sensor_msgs::NavSatFix::COVARIANCE_TYPE_UNKNOWN
                                     : sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
  impl_->Write(topic, receive_ns, msg);
}

void RosbagWriter::Close() {
  if (!impl_->open) return;
  impl_->open = false;
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    throw Error(impl_->path + ": closing the ROS bag failed (" + e.what() + ")");
  }
}

const std::string& RosbagWriter::path() const { return impl_->path; }

uint64_t RosbagWriter::MessagesWritten() const { return impl_->messages; }

}  // namespace forestinv::io
