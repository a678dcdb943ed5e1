#include "forestinv/io/tum.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "forestinv/core/error.hpp"

namespace forestinv::io {

std::string FormatStampSeconds(int64_t stamp_ns) {
  const bool negative = stamp_ns < 0;
  const uint64_t a = negative ? static_cast<uint64_t>(-(stamp_ns + 1)) + 1 : static_cast<uint64_t>(stamp_ns);
  return fmt::format("{}{}.{:09d}", negative ? "-" : "", a / 1000000000ull, a % 1000000000ull);
}

bool ParseStampSeconds(const std::string& text, int64_t* stamp_ns) {
  size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) negative = text[i++] == '-';
  int64_t whole = 0;
  size_t digits = 0;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
    whole = whole * 10 + (text[i++] - '0');
    ++digits;
  }
  int64_t frac = 0;
  int frac_digits = 0;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
      if (frac_digits < 9) {
        frac = frac * 10 + (text[i] - '0');
        ++frac_digits;
      }
      ++i;
      ++digits;
    }
  }
  if (digits == 0 || i != text.size()) return false;
  for (int k = frac_digits; k < 9; ++k) frac *= 10;
  const int64_t ns = whole * 1000000000LL + frac;
  *stamp_ns = negative ? -ns : ns;
  return true;
}

void WriteTum(const std::string& path, const std::vector<StampedPose>& poses) {
  std::ofstream out(path);
  if (!out) throw Error(path + ": cannot open for writing");
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& p : poses) {
    const Eigen::Vector3d t = p.world_from_body.translation();
    const Eigen::Quaterniond q(p.world_from_body.rotation());
    out << fmt::format("{} {:.6f} {:.6f} {:.6f} {:.9f} {:.9f} {:.9f} {:.9f}\n", FormatStampSeconds(p.stamp_ns),
                       t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  }
  if (!out) throw Error(path + ": write failed");
}

std::vector<StampedPose> ReadTum(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": no such file");
  std::vector<StampedPose> poses;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string stamp;
    double v[7];
    ss >> stamp;
    for (double& x : v) ss >> x;
    StampedPose p;
    if (!ss || !ParseStampSeconds(stamp, &p.stamp_ns)) {
      throw Error(path + ":" + std::to_string(line_no) + ": expected 'stamp tx ty tz qx qy qz qw'");
    }
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      throw Error(path + ":" + std::to_string(line_no) + ": quaternion is not unit length");
    }
    p.world_from_body = Eigen::Translation3d(v[0], v[1], v[2]) * q.normalized();
    poses.push_back(p);
  }
  return poses;
}

}  // namespace forestinv::io
