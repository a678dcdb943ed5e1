#pragma once
// Fixtures shared by the scan-folder tests (scan_folder, scan_stamps, imu_csv
// and point_time_rule): KITTI, PCD and imu.csv files written into a scratch
// folder, and the reader run over them.
#include <array>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/io/pcd.hpp"
#include "forestinv/io/scan_folder.hpp"
#include "support/test_support.hpp"

namespace forestinv::io::scan_folder_test {

using forestinv::testing::ScratchDir;
using forestinv::testing::WriteFile;
using Point4 = std::array<float, 4>;

inline constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
inline constexpr float kInf = std::numeric_limits<float>::infinity();

inline void WriteKitti(const std::string& path, const std::vector<Point4>& points) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(points.data()), std::streamsize(points.size() * sizeof(Point4)));
}

inline config::InputOptions Options() {
  config::InputOptions o;
  o.min_range_m = 0.3;
  return o;
}

inline std::vector<LogMessage> ReadAll(SurveyReader& reader) {
  std::vector<LogMessage> all;
  LogMessage m;
  while (reader.Next(&m)) all.push_back(m);
  return all;
}

inline std::string OpenError(const std::string& path, const config::InputOptions& options = Options()) {
  try {
    OpenScanFolder(path, options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

inline std::string ReadError(const std::string& path, const config::InputOptions& options = Options()) {
  try {
    auto reader = OpenScanFolder(path, options);
    ReadAll(*reader);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

inline bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Three KITTI scans written out of name order, stamps in KITTI's own notation.
inline void MakeKittiFolder(const ScratchDir& dir) {
  WriteKitti(dir / "000002.bin", {{3, 0, 0, 0.3f}});
  WriteKitti(dir / "000000.bin", {{1.5f, -2.25f, 0.5f, 0.75f}, {10, 0, 0, 0.0f}});
  WriteKitti(dir / "000001.bin", {{0, 2, 0, 0.5f}});
  WriteFile(dir / "times.txt", "0.000000e+00\n1.000000e-01\n2.000000e-01\n");
}

inline void WriteImu(const ScratchDir& dir, const std::string& text) { WriteFile(dir / "imu.csv", text); }

// A PCD scan folder whose scans carry per-point time in `field`.
inline void MakeTimedPcdFolder(const ScratchDir& dir, const char* field, FieldType type,
                               const std::vector<double>& times, const std::string& stamps) {
  for (int s = 0; s < 2; ++s) {
    PointCloud c;
    c.xyz = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 2, 0), Eigen::Vector3d(0, 0, 3)};
    c.AddField("intensity", FieldType::kFloat32, 10 + s);
    c.AddField(field, type) = times;
    WritePcd(dir / ("scan" + std::to_string(s) + ".pcd"), c);
  }
  WriteFile(dir / "times.txt", stamps);
}

}  // namespace forestinv::io::scan_folder_test
