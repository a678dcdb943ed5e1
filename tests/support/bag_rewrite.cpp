#include "support/bag_rewrite.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <map>

#include "forestinv/core/error.hpp"

namespace forestinv::testing {
namespace {

ros::Time RosTime(int64_t ns) {
  ros::Time t;
  t.fromNSec(uint64_t(ns));
  return t;
}

BagRecord Read(const rosbag::MessageInstance& m) {
  BagRecord r;
  r.topic = m.getTopic();
  r.receive_ns = int64_t(m.getTime().toNSec());
  if (auto cloud = m.instantiate<sensor_msgs::PointCloud2>()) {
    r.kind = BagRecord::Kind::kCloud;
    r.stamp_ns = int64_t(cloud->header.stamp.toNSec());
    r.height = cloud->height;
    r.width = cloud->width;
    r.point_step = cloud->point_step;
    r.row_step = cloud->row_step;
    for (const auto& f : cloud->fields) r.fields.push_back({f.name, f.offset, f.datatype, f.count});
    r.data = cloud->data;
    r.original = std::make_shared<const sensor_msgs::PointCloud2>(*cloud);
  } else if (auto imu = m.instantiate<sensor_msgs::Imu>()) {
    r.kind = BagRecord::Kind::kImu;
    r.stamp_ns = int64_t(imu->header.stamp.toNSec());
    r.original = std::make_shared<const sensor_msgs::Imu>(*imu);
  } else if (auto fix = m.instantiate<sensor_msgs::NavSatFix>()) {
    r.kind = BagRecord::Kind::kFix;
    r.stamp_ns = int64_t(fix->header.stamp.toNSec());
    r.original = std::make_shared<const sensor_msgs::NavSatFix>(*fix);
  } else {
    throw Error("RewriteBag: " + r.topic + ": unsupported type " + m.getDataType());
  }
  return r;
}

void Write(rosbag::Bag& bag, const BagRecord& r) {
  const ros::Time receive = RosTime(r.receive_ns);
  switch (r.kind) {
    case BagRecord::Kind::kCloud: {
      sensor_msgs::PointCloud2 msg = *std::static_pointer_cast<const sensor_msgs::PointCloud2>(r.original);
      msg.header.stamp = RosTime(r.stamp_ns);
      msg.height = r.height;
      msg.width = r.width;
      msg.point_step = r.point_step;
      msg.row_step = r.row_step;
      msg.fields.clear();
      for (const auto& f : r.fields) {
        sensor_msgs::PointField pf;
        pf.name = f.name;
        pf.offset = f.offset;
        pf.datatype = f.datatype;
        pf.count = f.count;
        msg.fields.push_back(pf);
      }
      msg.data = r.data;
      bag.write(r.topic, receive, msg);
      break;
    }
    case BagRecord::Kind::kImu: {
      sensor_msgs::Imu msg = *std::static_pointer_cast<const sensor_msgs::Imu>(r.original);
      msg.header.stamp = RosTime(r.stamp_ns);
      bag.write(r.topic, receive, msg);
      break;
    }
    case BagRecord::Kind::kFix: {
      sensor_msgs::NavSatFix msg = *std::static_pointer_cast<const sensor_msgs::NavSatFix>(r.original);
      msg.header.stamp = RosTime(r.stamp_ns);
      bag.write(r.topic, receive, msg);
      break;
    }
    case BagRecord::Kind::kOther:
      throw Error("RewriteBag: cannot write " + r.topic);
  }
}

}  // namespace

void RewriteBag(const std::string& in, const std::string& out, const BagEdit& edit) {
  rosbag::Bag src(in, rosbag::bagmode::Read);
  rosbag::Bag dst(out, rosbag::bagmode::Write);
  std::map<std::string, size_t> index;
  for (const rosbag::MessageInstance& m : rosbag::View(src)) {
    const BagRecord r = Read(m);
    for (const BagRecord& w : edit(r, index[r.topic]++)) Write(dst, w);
  }
  dst.close();
}

}  // namespace forestinv::testing
