#pragma once
// A scan folder's imu.csv (see scan_folder.hpp): a header line naming the
// columns, stamp_ns or stamp_s, gx, gy, gz, ax, ay, az and optionally qx, qy,
// qz, qw, in any order, then one sample per line.
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>

#include "forestinv/core/log_messages.hpp"

namespace forestinv::io {

// imu.csv, one sample per line; accelerations as written (unit decided by the caller).
class ImuCsv {
 public:
  // Reads the header line. Throws Error "<path> line 1: missing column ..."
  // or "<path>: cannot read the header line".
  explicit ImuCsv(const std::filesystem::path& path);

  // The next sample; false at the end of the file. Throws Error naming the
  // line (Where()) for a wrong number of values or a value that is no number.
  bool Read(ImuSample* s);

  // "<path> line <n>" of the line read last.
  std::string Where() const { return path_ + " line " + std::to_string(line_); }

 private:
  std::string path_;
  std::ifstream in_;
  int line_ = 0;
  size_t columns_ = 0;
  bool stamp_in_seconds_ = false;
  int index_[7] = {};
  int quaternion_[4] = {};
  bool has_orientation_ = false;
};

}  // namespace forestinv::io
