// The odometry's voxel centroids (odometry/voxel_grid.hpp VoxelCentroids) on
// the two inputs it gets:
//   scan     — a dense scan's 20k points at the 0.2 m registration voxel;
//   keyframe — a keyframe cloud when it closes: ~17 scans of ~10k centroids
//              each (a 20k-point MID360 between keyframes 1 m apart), 200k
//              points at the 0.05 m loop-closure voxel, nearly one per voxel.
// Points lie on random surfaces (planes of a few metres) within 60 m of the
// sensor, as a forest scan's do. Prints the time per point (counter time_per_point).
// Also the output map (VoxelMap) at the end of a survey: ToCloud with the
// rarely-hit filter over 3.6M voxels of 5 cm from 300 scans (counter time_per_voxel).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "forestinv/odometry/voxel_grid.hpp"

namespace {

std::vector<Eigen::Vector3d> SurfacePoints(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  points.reserve(n);
  while (points.size() < n) {
    // A patch: a centre within 60 m, two in-plane directions, ~500 points.
    const Eigen::Vector3d centre(60 * u(rng), 60 * u(rng), 10 + 10 * u(rng));
    const Eigen::Vector3d a = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3d b = a.cross(Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
    for (int i = 0; i < 500 && points.size() < n; ++i) points.push_back(centre + 2.0 * u(rng) * a + 2.0 * u(rng) * b);
  }
  return points;
}

void Run(benchmark::State& state, size_t n, double voxel_m) {
  const auto points = SurfacePoints(n, 7);
  size_t out = 0;
  for (auto _ : state) {
    const auto centroids = forestinv::odometry::VoxelCentroids(points, voxel_m);
    out = centroids.size();
    benchmark::DoNotOptimize(centroids.data());
  }
  state.counters["centroids"] = static_cast<double>(out);
  // Seconds per point, printed with an SI prefix (e.g. 80n = 80 ns).
  state.counters["time_per_point"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_VoxelCentroidsScan(benchmark::State& state) { Run(state, 20000, 0.2); }
void BM_VoxelCentroidsKeyframe(benchmark::State& state) { Run(state, 200000, 0.05); }

void BM_OutputMapToCloud(benchmark::State& state) {
  forestinv::odometry::VoxelMap map(0.05);
  // Scans of 20k points over the same surfaces, each pass a little off the
  // last (range noise): most voxels hit many times, a shell hit rarely.
  const auto surfaces = SurfacePoints(2000000, 11);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3d> scan;
  for (uint32_t s = 0; s < 300; ++s) {
    scan.clear();
    for (size_t i = 0; i < 20000; ++i) {
      scan.push_back(surfaces[(s * 7919 + i * 104729) % surfaces.size()] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
    map.Add(scan, {}, s);
  }
  size_t kept = 0, dropped = 0;
  for (auto _ : state) {
    const auto cloud = map.ToCloud(0.1, &dropped);
    kept = cloud.size();
  }
  state.counters["voxels"] = static_cast<double>(map.size());
  state.counters["dropped"] = static_cast<double>(dropped);
  state.counters["kept"] = static_cast<double>(kept);
  state.counters["time_per_voxel"] = benchmark::Counter(static_cast<double>(map.size()),
                                                        benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_VoxelCentroidsScan)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelCentroidsKeyframe)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OutputMapToCloud)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
