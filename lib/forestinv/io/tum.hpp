#pragma once
// Trajectories in the TUM format used by evo and most SLAM tools:
// "stamp_s tx ty tz qx qy qz qw" per line, stamps in seconds with nanosecond
// digits, '#' comments.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::io {

struct StampedPose {
  int64_t stamp_ns = 0;
  Eigen::Isometry3d world_from_body = Eigen::Isometry3d::Identity();
};

// The pose a fraction f of the way from a to b: linear in position, slerp in rotation.
inline Eigen::Isometry3d InterpolatePose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double f) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = (1 - f) * a.translation() + f * b.translation();
  out.linear() = Eigen::Quaterniond(a.linear()).slerp(f, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  return out;
}

// The pose at stamp_ns on `poses` (sorted by stamp, not empty), interpolated
// between the two around it; the first or last pose outside their span.
inline Eigen::Isometry3d PoseAt(const std::vector<StampedPose>& poses, int64_t stamp_ns) {
  auto it = poses.begin();
  auto count = poses.end() - poses.begin();
  while (count > 0) {  // lower_bound by stamp, without <algorithm> in every includer
    const auto half = count / 2;
    if ((it + half)->stamp_ns < stamp_ns) {
      it += half + 1;
      count -= half + 1;
    } else {
      count = half;
    }
  }
  if (it == poses.begin()) return poses.front().world_from_body;
  if (it == poses.end()) return poses.back().world_from_body;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  return InterpolatePose(a.world_from_body, b.world_from_body,
                         static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns));
}

void WriteTum(const std::string& path, const std::vector<StampedPose>& poses);
// Throws Error naming the file and line on malformed input.
std::vector<StampedPose> ReadTum(const std::string& path);

// "1700000000.123456789" — exact decimal seconds of a nanosecond stamp.
std::string FormatStampSeconds(int64_t stamp_ns);
// Parses decimal seconds to the nearest nanosecond without double rounding
// of the integer part. Returns false on malformed text.
bool ParseStampSeconds(const std::string& text, int64_t* stamp_ns);

}  // namespace forestinv::io
