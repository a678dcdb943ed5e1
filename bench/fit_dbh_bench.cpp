// Stem-fitting throughput: 500 synthetic stems built here (DBH 12–40 cm, lean
// up to 8°, seen over 150–360° of their circumference, 1 cm of range noise
// along the line of sight, elliptical sections up to 1 − minor/major = 0.08,
// 4000 trunk points over 3.5 m each, 20 % of them clutter), fitted with the
// default fit_dbh options on 1 and 2 threads: trees/s and ms per tree, plus
// the DBH error against the generating section (its perimeter / π) so a
// faster setting that costs accuracy shows. Also one robust circle fit, and
// the crown assignment of 2 M crown points to the 500 stems.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <random>

#include "forestinv/core/semantic_class.hpp"
#include "forestinv/trees/circle_fit.hpp"
#include "forestinv/trees/stem_fit.hpp"
#include "forestinv/trees/tree_height.hpp"

namespace {

using forestinv::FieldType;
using forestinv::PointCloud;
using forestinv::SemanticClass;
namespace trees = forestinv::trees;

constexpr double kPi = 3.14159265358979323846;
constexpr int kStems = 500;
constexpr int kPointsPerStem = 4000;

struct Forest {
  PointCloud map;
  std::vector<trees::StemPoints> stems;
  std::vector<double> tape_dbh_m;  // the generating section's perimeter / π
  std::vector<uint32_t> crown;
};

// Stems on a 5 m grid on flat ground (height_m = z), each seen from a far
// sensor in one direction: points spread over the visible sector, noise along
// the line of sight, plus clutter (branch stubs, understory) around the stem.
const Forest& MakeForest() {
  static const Forest forest = [] {
    Forest f;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> noise(0, 0.01);
    auto& label = f.map.AddField("label", FieldType::kUInt8);
    auto& height = f.map.AddField("height_m", FieldType::kFloat32);
    const auto add = [&](const Eigen::Vector3d& p, SemanticClass c) {
      f.map.xyz.push_back(p);
      label.push_back(static_cast<double>(c));
      height.push_back(p.z());
      return static_cast<uint32_t>(f.map.size() - 1);
    };
    for (int i = 0; i < kStems; ++i) {
      const Eigen::Vector3d base(5.0 * (i % 25), 5.0 * (i / 25), 0);
      const double r = 0.06 + 0.14 * u(rng), e = 0.08 * u(rng), major = kPi * u(rng);
      const double lean = 8 * kPi / 180 * u(rng), azimuth = 2 * kPi * u(rng);
      const double span = (150 + 210 * u(rng)) * kPi / 180, view = 2 * kPi * u(rng);
      const Eigen::Vector3d d(std::sin(lean) * std::cos(azimuth), std::sin(lean) * std::sin(azimuth),
                              std::cos(lean));
      const Eigen::Vector3d e1 = (Eigen::Vector3d::UnitX() - d.x() * d).normalized(), e2 = d.cross(e1);
      const double a = r / std::sqrt(1 - e), b = r * std::sqrt(1 - e);
      const double h = (a - b) * (a - b) / ((a + b) * (a + b));
      f.tape_dbh_m.push_back((a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h))));
      trees::StemPoints stem;
      stem.tree_id = i + 1;
      for (int k = 0; k < kPointsPerStem; ++k) {
        const double s = 3.5 * u(rng);
        if (k % 5 == 0) {  // clutter within 0.6 m of the stem
          stem.point_indices.push_back(
              add(base + s * d + 0.6 * (2 * u(rng) - 1) * e1 + 0.6 * (2 * u(rng) - 1) * e2,
                  SemanticClass::kTrunk));
          continue;
        }
        const double t = view - span / 2 + span * u(rng);
        const Eigen::Vector3d ray = std::cos(view) * e1 + std::sin(view) * e2;  // towards the sensor
        const Eigen::Vector3d p = base + s * d +
                                  a * std::cos(t - major) * (std::cos(major) * e1 + std::sin(major) * e2) +
                                  b * std::sin(t - major) * (-std::sin(major) * e1 + std::cos(major) * e2);
        stem.point_indices.push_back(add(p + noise(rng) * ray, SemanticClass::kTrunk));
      }
      f.stems.push_back(std::move(stem));
      for (int k = 0; k < 4000; ++k) {  // a crown from 8 to 16 m
        const double z = 8 + 8 * u(rng), rr = 2.5 * std::sqrt(u(rng)), az = 2 * kPi * u(rng);
        f.crown.push_back(add(base + z / d.z() * d + Eigen::Vector3d(rr * std::cos(az), rr * std::sin(az), 0),
                              SemanticClass::kFoliage));
      }
    }
    return f;
  }();
  return forest;
}

void BM_FitStems(benchmark::State& state) {
  const Forest& f = MakeForest();
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                              static_cast<size_t>(state.range(0)));
  std::vector<trees::StemFit> fits;
  double seconds = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    fits = trees::FitStems(f.map, f.stems, forestinv::config::FitDbhOptions(), 1);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    benchmark::DoNotOptimize(fits.data());
  }
  double sum = 0, sum_sq = 0;
  int ok = 0, n = 0;
  for (size_t i = 0; i < fits.size(); ++i) {
    ok += fits[i].ok ? 1 : 0;
    if (std::isnan(fits[i].dbh_m)) continue;
    const double e = fits[i].dbh_m - f.tape_dbh_m[i];
    sum += e;
    sum_sq += e * e;
    ++n;
  }
  state.counters["trees_per_s"] =
      benchmark::Counter(static_cast<double>(kStems) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["ms_per_tree"] = 1e3 * seconds / (static_cast<double>(kStems) * state.iterations());
  state.counters["ok"] = ok;
  state.counters["dbh_bias_mm"] = 1e3 * sum / n;
  state.counters["dbh_rmse_mm"] = 1e3 * std::sqrt(sum_sq / n);
}
BENCHMARK(BM_FitStems)->Arg(1)->Arg(2)->UseRealTime()->Iterations(2)->Unit(benchmark::kMillisecond);

void BM_FitCircle(benchmark::State& state) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 150; ++i) {
    const double a = kPi * (i + 0.5) / 150;
    pts.emplace_back(0.15 * std::cos(a), 0.15 * std::sin(a) + noise(rng));
  }
  for (int i = 0; i < 30; ++i) pts.emplace_back(0.3 * std::cos(i), 0.3 * std::sin(3.0 * i));
  const forestinv::config::FitDbhOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(trees::FitCircle(pts, options, 1));
  state.counters["points"] = static_cast<double>(pts.size());
}
BENCHMARK(BM_FitCircle)->Unit(benchmark::kMicrosecond);

void BM_AssignCrowns(benchmark::State& state) {
  const Forest& f = MakeForest();
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                              static_cast<size_t>(state.range(0)));
  static const std::vector<trees::StemFit> fits =
      trees::FitStems(f.map, f.stems, forestinv::config::FitDbhOptions(), 1);
  const auto axes = trees::StemAxisPositions(f.map, f.stems, fits);
  for (auto _ : state) benchmark::DoNotOptimize(trees::AssignCrownPoints(f.map, f.crown, axes, 4.0));
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(f.crown.size()) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AssignCrowns)->Arg(1)->Arg(2)->UseRealTime()->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
