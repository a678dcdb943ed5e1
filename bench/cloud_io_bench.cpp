// Point-cloud file throughput: writing and reading a ~1 M point map (the
// fields a labelled inventory map carries) as LAS, PCD and PLY. Reports
// points/s and bytes/s; the files live in a temporary folder removed at exit.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>
#include <string>
#include <unistd.h>

#include "forestinv/io/las.hpp"
#include "forestinv/io/pcd.hpp"
#include "forestinv/io/ply.hpp"

namespace {

namespace fs = std::filesystem;
using forestinv::FieldType;
using forestinv::PointCloud;

constexpr size_t kPoints = 1'000'000;

// A 50 × 50 m plot with 30 m of canopy at UTM-like eastings/northings, so the
// LAS offset and the PCD/PLY float64 coordinate rule are exercised as in use.
const PointCloud& MapCloud() {
  static const PointCloud cloud = [] {
    PointCloud c;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    c.xyz.reserve(kPoints);
    for (size_t i = 0; i < kPoints; ++i) {
      c.xyz.emplace_back(612000.0 + 50 * u(rng), 5112000.0 + 50 * u(rng), 230.0 + 30 * u(rng));
    }
    auto& intensity = c.AddField("intensity", FieldType::kUInt16);
    auto& cls = c.AddField("classification", FieldType::kUInt8);
    auto& gps = c.AddField("gps_time", FieldType::kFloat64);
    auto& label = c.AddField("label", FieldType::kUInt8);
    auto& tree = c.AddField("tree_id", FieldType::kInt32);
    auto& height = c.AddField("height_m", FieldType::kFloat32);
    for (size_t i = 0; i < kPoints; ++i) {
      intensity[i] = double(rng() % 65536);
      cls[i] = double(rng() % 6);
      gps[i] = 1.7e9 + double(i) * 1e-5;
      label[i] = double(rng() % 4);
      tree[i] = double(int(rng() % 400) - 1);
      height[i] = double(float(c.xyz[i].z() - 230.0));
    }
    return c;
  }();
  return cloud;
}

// The scratch folder, created once and removed when the program ends.
const fs::path& ScratchDir() {
  struct Dir {
    fs::path path = fs::temp_directory_path() / ("forestinv_cloud_io_bench_" + std::to_string(::getpid()));
    Dir() { fs::create_directories(path); }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

void Report(benchmark::State& state, const std::string& path) {
  state.counters["points/s"] = benchmark::Counter(double(kPoints), benchmark::Counter::kIsIterationInvariantRate);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(fs::file_size(path)));
}

template <class WriteFn>
void WriteBench(benchmark::State& state, const char* name, WriteFn write) {
  const PointCloud& cloud = MapCloud();
  const std::string path = (ScratchDir() / name).string();
  for (auto _ : state) write(path, cloud);
  Report(state, path);
}

template <class ReadFn, class WriteFn>
void ReadBench(benchmark::State& state, const char* name, ReadFn read, WriteFn write) {
  const std::string path = (ScratchDir() / name).string();
  if (!fs::exists(path)) write(path, MapCloud());
  for (auto _ : state) {
    PointCloud c = read(path);
    benchmark::DoNotOptimize(c.xyz.data());
  }
  Report(state, path);
}

void WriteLasFile(const std::string& p, const PointCloud& c) { forestinv::io::WriteLas(p, c); }
void WritePcdFile(const std::string& p, const PointCloud& c) { forestinv::io::WritePcd(p, c); }
void WritePlyFile(const std::string& p, const PointCloud& c) { forestinv::io::WritePly(p, c); }
PointCloud ReadLasFile(const std::string& p) { return forestinv::io::ReadLas(p); }
PointCloud ReadPcdFile(const std::string& p) { return forestinv::io::ReadPcd(p); }
PointCloud ReadPlyFile(const std::string& p) { return forestinv::io::ReadPly(p); }

void BM_WriteLas(benchmark::State& s) { WriteBench(s, "map.las", WriteLasFile); }
void BM_ReadLas(benchmark::State& s) { ReadBench(s, "map.las", ReadLasFile, WriteLasFile); }
void BM_WritePcd(benchmark::State& s) { WriteBench(s, "map.pcd", WritePcdFile); }
void BM_ReadPcd(benchmark::State& s) { ReadBench(s, "map.pcd", ReadPcdFile, WritePcdFile); }
void BM_WritePly(benchmark::State& s) { WriteBench(s, "map.ply", WritePlyFile); }
void BM_ReadPly(benchmark::State& s) { ReadBench(s, "map.ply", ReadPlyFile, WritePlyFile); }

}  // namespace

BENCHMARK(BM_WriteLas)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadLas)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WritePcd)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPcd)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WritePly)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPly)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
