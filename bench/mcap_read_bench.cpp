// Throughput of reading ROS 2 MCAP bags from the page cache: a synthetic
// survey of Ouster-style scans (20,000 points × 32 B) and 200 Hz IMU, about
// 1 GB of messages (FORESTINV_BENCH_MCAP_MB to change it), is written once
// per chunk compression (none, lz4, zstd) to the temp folder, read while it is
// still cached, and deleted at exit. Figures:
//   BM_McapRead/*   the MCAP layer (index, decompression, CRC-32, message
//                   bytes): bytes_per_second of the file, payload MB/s;
//   BM_OpenSurvey   the whole reader as `run` uses it (CDR, PointCloud2
//                   decoding into scans): scans/s and file MB/s.
// The target is disk speed: ≥ 500 MB/s from the page cache.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "forestinv/io/mcap_reader.hpp"
#include "forestinv/io/ros2_writer.hpp"
#include "forestinv/io/survey_reader.hpp"

namespace {

namespace fs = std::filesystem;
using forestinv::io::LogMessage;

constexpr uint32_t kPoints = 20000;
constexpr uint32_t kPointStep = 32;
constexpr int64_t kStartNs = 1'700'000'000'000'000'000;
constexpr int64_t kScanPeriodNs = 100'000'000;
constexpr int kImuPerScan = 20;

struct BenchFile {
  std::string folder, file;
  uint64_t file_bytes = 0, payload_bytes = 0;
  size_t scans = 0;
};

std::map<std::string, BenchFile>& Files() {
  static std::map<std::string, BenchFile> files;
  return files;
}

uint64_t TargetBytes() {
  const char* mb = std::getenv("FORESTINV_BENCH_MCAP_MB");
  return uint64_t(mb ? std::atof(mb) : 1024.0) * 1'000'000;
}

// Ouster layout: x y z intensity float32, t uint32 ns, reflectivity, ring uint16,
// padded to 32 bytes. Coordinates carry sensor-like noise so that the chunks
// compress like real ones, not like a pattern.
std::vector<uint8_t> ScanBytes(int k, forestinv::io::RawPointCloud2* layout) {
  std::vector<uint8_t> data(size_t(kPoints) * kPointStep, 0);
  uint32_t rng = 2654435761u * uint32_t(k + 1);
  for (uint32_t i = 0; i < kPoints; ++i) {
    rng = rng * 1664525u + 1013904223u;
    const double azimuth = 2 * M_PI * i / kPoints, range = 2.0 + (rng >> 8) * (28.0 / 16777216.0);
    const float xyzi[4] = {float(range * std::cos(azimuth)), float(range * std::sin(azimuth)),
                           float((i % 64) * 0.05 - 1.6), float(rng & 0xff)};
    const uint32_t t = i * (kScanPeriodNs / kPoints);
    const uint16_t reflectivity = uint16_t(rng >> 20), ring = uint16_t(i % 64);
    uint8_t* p = data.data() + size_t(i) * kPointStep;
    std::memcpy(p, xyzi, 16);
    std::memcpy(p + 16, &t, 4);
    std::memcpy(p + 20, &reflectivity, 2);
    std::memcpy(p + 22, &ring, 2);
  }
  layout->height = 1;
  layout->width = kPoints;
  layout->point_step = kPointStep;
  layout->row_step = kPointStep * kPoints;
  layout->fields = {{"x", 0, forestinv::io::kPfFloat32, 1},          {"y", 4, forestinv::io::kPfFloat32, 1},
                    {"z", 8, forestinv::io::kPfFloat32, 1},          {"intensity", 12, forestinv::io::kPfFloat32, 1},
                    {"t", 16, forestinv::io::kPfUInt32, 1},          {"reflectivity", 20, forestinv::io::kPfUInt16, 1},
                    {"ring", 22, forestinv::io::kPfUInt16, 1}};
  return data;
}

const BenchFile& File(const std::string& compression) {
  auto it = Files().find(compression);
  if (it != Files().end()) return it->second;
  BenchFile f;
  f.folder = (fs::temp_directory_path() /
              ("forestinv_mcap_bench_" + std::to_string(getpid()) + "_" + (compression.empty() ? "none" : compression)))
                 .string();
  fs::remove_all(f.folder);
  forestinv::io::Ros2WriterOptions o;
  o.mcap_compression = compression;
  o.mcap_chunk_size_bytes = 4 << 20;
  {
    forestinv::io::Ros2BagWriter w(f.folder, o);
    forestinv::io::RawPointCloud2 layout;
    forestinv::ImuSample imu;
    imu.accel_m_s2 = {0.01, -0.02, 9.81};
    imu.gyro_rad_s = {0.001, 0.002, -0.001};
    // A few distinct scans, repeated: generating 1 GB of noise would take longer than reading it.
    std::vector<std::vector<uint8_t>> scans;
    for (int k = 0; k < 8; ++k) scans.push_back(ScanBytes(k, &layout));
    for (int k = 0; f.payload_bytes < TargetBytes(); ++k) {
      const int64_t stamp_ns = kStartNs + k * kScanPeriodNs;
      for (int j = 0; j < kImuPerScan; ++j) {
        imu.stamp_ns = stamp_ns + j * (kScanPeriodNs / kImuPerScan);
        w.WriteImu("/ouster/imu", imu.stamp_ns, imu, 1.0, "os_imu");
      }
      layout.data = scans[size_t(k) % scans.size()].data();
      layout.data_size = scans[size_t(k) % scans.size()].size();
      w.WritePointCloud2("/ouster/points", stamp_ns + kScanPeriodNs, layout, stamp_ns, "os_lidar", true);
      f.payload_bytes += layout.data_size + kImuPerScan * 324;
      ++f.scans;
    }
    w.Close();
    f.file = w.files().front();
  }
  f.file_bytes = fs::file_size(f.file);
  return Files().emplace(compression, f).first->second;
}

void McapRead(benchmark::State& state, const std::string& compression) {
  const BenchFile& f = File(compression);
  uint64_t messages = 0, checksum = 0, bytes = 0;
  for (auto _ : state) {
    forestinv::io::McapReader reader(f.file);
    for (const auto& ref : reader.messages()) {
      const auto m = reader.Read(ref);
      checksum += m.data[0] + m.data[m.size - 1];
      bytes += m.size;
      ++messages;
    }
  }
  benchmark::DoNotOptimize(checksum);
  state.SetBytesProcessed(int64_t(f.file_bytes * state.iterations()));
  state.counters["payload_MB/s"] = benchmark::Counter(double(bytes) / 1e6, benchmark::Counter::kIsRate);
  state.counters["file_MB"] = double(f.file_bytes) / 1e6;
  state.counters["ratio"] = double(bytes) / double(state.iterations()) / double(f.file_bytes);
}

void BM_McapRead_None(benchmark::State& state) { McapRead(state, ""); }
void BM_McapRead_Lz4(benchmark::State& state) { McapRead(state, "lz4"); }
void BM_McapRead_Zstd(benchmark::State& state) { McapRead(state, "zstd"); }

void BM_OpenSurvey_Zstd(benchmark::State& state) {
  const BenchFile& f = File("zstd");
  uint64_t scans = 0, points = 0;
  for (auto _ : state) {
    auto reader = forestinv::io::OpenSurvey(f.folder, {});
    LogMessage m;
    while (reader->Next(&m)) {
      if (m.kind != LogMessage::Kind::kScan) continue;
      ++scans;
      points += m.scan.cloud.size();
    }
  }
  state.SetBytesProcessed(int64_t(f.file_bytes * state.iterations()));
  state.counters["scans/s"] = benchmark::Counter(double(scans), benchmark::Counter::kIsRate);
  state.counters["points/s"] = benchmark::Counter(double(points), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_McapRead_None)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_McapRead_Lz4)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_McapRead_Zstd)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_OpenSurvey_Zstd)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  for (const auto& [compression, f] : Files()) fs::remove_all(f.folder);
  return 0;
}
