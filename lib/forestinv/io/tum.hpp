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

void WriteTum(const std::string& path, const std::vector<StampedPose>& poses);
// Throws Error naming the file and line on malformed input.
std::vector<StampedPose> ReadTum(const std::string& path);

// "1700000000.123456789" — exact decimal seconds of a nanosecond stamp.
std::string FormatStampSeconds(int64_t stamp_ns);
// Parses decimal seconds to the nearest nanosecond without double rounding
// of the integer part. Returns false on malformed text.
bool ParseStampSeconds(const std::string& text, int64_t* stamp_ns);

}  // namespace forestinv::io
