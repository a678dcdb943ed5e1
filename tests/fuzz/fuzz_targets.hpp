#pragma once
// One function per parser that reads user files: it feeds the bytes to the
// parser the way forestinv does and returns normally or throws
// forestinv::Error. Anything else (a crash, a sanitizer report, another
// exception, a hang, unbounded memory) is a bug. The libFuzzer mains in
// tests/fuzz/*_fuzz.cpp call these, and so does the regression test
// (tests/io/fuzz_regressions_test.cpp) on every file in
// tests/fuzz/regressions/<target>/, in the ordinary build.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace forestinv::fuzz {

void FuzzRosbagScanner(const uint8_t* data, size_t size);   // ROS 1 bag records (BagScanner)
void FuzzRosbagReader(const uint8_t* data, size_t size);    // a whole .bag through OpenSurvey
void FuzzRos1Messages(const uint8_t* data, size_t size);    // serialized ROS 1 PointCloud2/Imu/NavSatFix
void FuzzMcap(const uint8_t* data, size_t size);            // MCAP records and chunks
void FuzzCdrMessages(const uint8_t* data, size_t size);     // CDR PointCloud2/Imu/NavSatFix
void FuzzPointCloud2Layout(const uint8_t* data, size_t size);  // field layouts against their data
void FuzzDb3(const uint8_t* data, size_t size);             // rosbag2 sqlite3 rows
void FuzzRos2Metadata(const uint8_t* data, size_t size);    // metadata.yaml
void FuzzLas(const uint8_t* data, size_t size);             // LAS header and point records
void FuzzPcd(const uint8_t* data, size_t size);             // PCD header and points
void FuzzPly(const uint8_t* data, size_t size);             // PLY header and points
void FuzzConfig(const uint8_t* data, size_t size);          // --config JSON

struct FuzzTarget {
  const char* name;  // "mcap": tests/fuzz/regressions/mcap/, build target mcap_fuzz
  void (*run)(const uint8_t*, size_t);
};
const std::vector<FuzzTarget>& FuzzTargets();

}  // namespace forestinv::fuzz
