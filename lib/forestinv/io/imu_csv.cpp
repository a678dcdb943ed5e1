#include "forestinv/io/imu_csv.hpp"

#include <algorithm>
#include <charconv>
#include <sstream>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/io/scan_stamps.hpp"

namespace forestinv::io {
namespace {

bool ParseDouble(const std::string& s, double* v) {
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, *v);
  return r.ec == std::errc() && r.ptr == end;
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  const size_t b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(Trim(cell));
  return cells;
}

}  // namespace

ImuCsv::ImuCsv(const std::filesystem::path& path) : path_(path.string()), in_(path) {
  std::string header;
  if (!in_ || !std::getline(in_, header)) throw Error(path_ + ": cannot read the header line");
  line_ = 1;
  const std::vector<std::string> names = SplitCsv(header);
  columns_ = names.size();
  auto find = [&](const char* name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? -1 : int(it - names.begin());
  };
  stamp_in_seconds_ = find("stamp_ns") < 0 && find("stamp_s") >= 0;
  index_[0] = stamp_in_seconds_ ? find("stamp_s") : find("stamp_ns");
  const char* kRequired[] = {"gx", "gy", "gz", "ax", "ay", "az"};
  for (int k = 0; k < 6; ++k) index_[1 + k] = find(kRequired[k]);
  for (int k = 0; k < 7; ++k) {
    if (index_[k] < 0) {
      throw Error(path_ + " line 1: missing column '" + (k == 0 ? "stamp_ns" : kRequired[k - 1]) +
                  "' (expected stamp_ns or stamp_s, gx, gy, gz, ax, ay, az)");
    }
  }
  const char* kQuaternion[] = {"qx", "qy", "qz", "qw"};
  for (int k = 0; k < 4; ++k) quaternion_[k] = find(kQuaternion[k]);
  has_orientation_ = std::all_of(std::begin(quaternion_), std::end(quaternion_), [](int i) { return i >= 0; });
}

bool ImuCsv::Read(ImuSample* s) {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_;
    if (Trim(line).empty()) continue;
    const std::vector<std::string> cells = SplitCsv(line);
    if (cells.size() != columns_) {
      throw Error(Where() + ": expected " + std::to_string(columns_) + " values, found " +
                  std::to_string(cells.size()));
    }
    const std::string& stamp = cells[size_t(index_[0])];
    const bool stamp_ok = stamp_in_seconds_ ? ParseSecondsNs(stamp, &s->stamp_ns)
                                            : std::from_chars(stamp.data(), stamp.data() + stamp.size(),
                                                              s->stamp_ns).ptr == stamp.data() + stamp.size();
    if (!stamp_ok || stamp.empty()) throw Error(Where() + ": cannot read stamp '" + stamp + "'");
    double v[6];
    for (int k = 0; k < 6; ++k) {
      if (!ParseDouble(cells[size_t(index_[1 + k])], &v[k])) {
        throw Error(Where() + ": cannot read value '" + cells[size_t(index_[1 + k])] + "'");
      }
    }
    s->gyro_rad_s = Eigen::Vector3d(v[0], v[1], v[2]);
    s->accel_m_s2 = Eigen::Vector3d(v[3], v[4], v[5]);
    s->has_orientation = has_orientation_;
    for (int k = 0; k < 4 && has_orientation_; ++k) {
      if (!ParseDouble(cells[size_t(quaternion_[k])], &s->orientation_xyzw[k])) {
        throw Error(Where() + ": cannot read quaternion value '" + cells[size_t(quaternion_[k])] + "'");
      }
    }
    return true;
  }
  return false;
}

}  // namespace forestinv::io
