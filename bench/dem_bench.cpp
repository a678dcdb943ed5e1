// DEM throughput: BuildDem (thin, outlier check, Delaunay TIN, rasterise) and
// HeightAboveGround on ~1 M ground points over a 25 × 25 m and a 100 × 100 m
// plot at UTM-like coordinates, plus the bare Delaunay triangulation of the
// thinned points. Reports points/s and milliseconds per run.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <map>
#include <random>

#include "forestinv/config/dem_options.hpp"
#include "forestinv/dem/delaunay.hpp"
#include "forestinv/dem/dem_builder.hpp"
#include "forestinv/dem/ground_outliers.hpp"
#include "forestinv/dem/ground_thin.hpp"
#include "forestinv/dem/height_normalize.hpp"

namespace {

using forestinv::dem::DemExtent;

constexpr size_t kPoints = 1'000'000;
constexpr double kX0 = 612000.0, kY0 = 5112000.0;

// Undulating forest floor on a 10° slope with 1 cm noise and 3 % of points up
// to 1 m above it (ground-labelled shrubs), uniform over a side_m square.
const std::vector<Eigen::Vector3d>& Ground(int side_m) {
  static std::map<int, std::vector<Eigen::Vector3d>> cache;
  auto& points = cache[side_m];
  if (!points.empty()) return points;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, side_m), up(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  points.reserve(kPoints);
  for (size_t i = 0; i < kPoints; ++i) {
    const double x = u(rng), y = u(rng);
    double z = 230 + std::tan(10 * M_PI / 180) * x + 0.4 * std::sin(x / 7) * std::cos(y / 5) + noise(rng);
    if (i % 33 == 0) z += up(rng);
    points.emplace_back(kX0 + x, kY0 + y, z);
  }
  return points;
}

DemExtent Extent(int side_m) { return {kX0, kY0, kX0 + side_m, kY0 + side_m}; }

// Runs `body` once per iteration and reports wall-clock ms per run and
// `points` per second (Google Benchmark's own rate counters use CPU time
// unless told otherwise; wall clock is what a user waits for).
template <class F>
void Timed(benchmark::State& state, size_t points, F&& body) {
  double seconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double runs = static_cast<double>(state.iterations());
  state.counters["ms"] = 1e3 * seconds / runs;
  state.counters["Mpoints_per_s"] = 1e-6 * static_cast<double>(points) * runs / seconds;
}

void BM_BuildDem(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const auto& ground = Ground(side);
  forestinv::dem::DemResult result;
  Timed(state, ground.size(), [&] {
    result = forestinv::dem::BuildDem(ground, Extent(side), forestinv::config::DemOptions());
    benchmark::DoNotOptimize(result.dem.values.data());
  });
  state.counters["tin_vertices"] = double(result.ground_points_used);
  state.counters["rejected"] = double(result.rejected_above_neighbours + result.rejected_below_neighbours);
  state.counters["cells"] = double(result.dem.values.size());
}
BENCHMARK(BM_BuildDem)->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();

// The stages of BuildDem on their own.
void BM_ThinLowest(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const auto& ground = Ground(side);
  Timed(state, ground.size(), [&] { benchmark::DoNotOptimize(forestinv::dem::ThinLowest(ground, 0.1).data()); });
}
BENCHMARK(BM_ThinLowest)->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RejectGroundOutliers(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const auto thinned = forestinv::dem::ThinLowest(Ground(side), 0.1);
  Timed(state, thinned.size(), [&] {
    const auto r = forestinv::dem::RejectGroundOutliers(thinned, forestinv::config::DemOptions());
    benchmark::DoNotOptimize(r.kept.data());
  });
  state.counters["points"] = double(thinned.size());
}
BENCHMARK(BM_RejectGroundOutliers)->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Delaunay(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const auto thinned = forestinv::dem::ThinLowest(Ground(side), 0.1);
  std::vector<Eigen::Vector2d> xy(thinned.size());
  for (size_t i = 0; i < thinned.size(); ++i) xy[i] = thinned[i].head<2>();
  Timed(state, xy.size(), [&] {
    forestinv::dem::Delaunay d(xy);
    benchmark::DoNotOptimize(d.triangles().data());
  });
  state.counters["points"] = double(xy.size());
}
BENCHMARK(BM_Delaunay)->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_HeightAboveGround(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const auto& ground = Ground(side);
  const auto dem = forestinv::dem::BuildDem(ground, Extent(side), forestinv::config::DemOptions()).dem;
  Timed(state, ground.size(), [&] {
    auto height = forestinv::dem::HeightAboveGround(ground, dem);
    benchmark::DoNotOptimize(height.data());
  });
}
BENCHMARK(BM_HeightAboveGround)->Arg(25)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
