// Throughput of the cluster stage's algorithms on ~1 M trunk points: 400 stems
// (some touching pairs, some broken by an occlusion gap, leaning up to 10°,
// seen over 120–360° of their circumference), 2,500 points each in the
// 0.5–3 m band. DBSCAN alone and the whole stem clustering (DBSCAN, split,
// merge, rules, ids), each on 1 and 2 threads. Figures: ms per run (the time
// column) and points/s.
//
// BM_SurveyAccuracy simulates surveys longer and denser than the unit test's
// (the scenario presets, shortened) and reports recall and precision of the
// clusters against their truth, with the truth labels and DEM.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/io/geotiff.hpp"
#include "forestinv/pipeline/sim_truth_writer.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "forestinv/trees/dbscan.hpp"
#include "forestinv/trees/stem_clusters.hpp"

namespace {

using forestinv::PointCloud;
namespace trees = forestinv::trees;

constexpr double kPi = 3.14159265358979323846;
constexpr int kGrid = 20;              // stems per row: 20 × 20
constexpr int kPointsPerStem = 2500;   // in the band
constexpr double kSpacingM = 2.0;

// Surface points of one stem between heights h0 and h1 on a visible arc.
void AddStem(PointCloud* map, const Eigen::Vector2d& base, const Eigen::Vector3d& axis, double radius_m,
             double h0, double h1, double arc_start, double arc_span, int n, std::mt19937_64* rng) {
  const Eigen::Vector3d u = axis.cross(Eigen::Vector3d::UnitX()).cross(axis).normalized();
  const Eigen::Vector3d v = axis.cross(u);
  std::uniform_real_distribution<double> h(h0, h1), a(arc_start, arc_start + arc_span);
  std::normal_distribution<double> noise(0.0, 0.008);
  auto& label = map->AddField("label", forestinv::FieldType::kUInt8);
  auto& height = map->AddField("height_m", forestinv::FieldType::kFloat32);
  for (int i = 0; i < n; ++i) {
    const double z = h(*rng), t = a(*rng);
    const Eigen::Vector3d p = Eigen::Vector3d(base.x(), base.y(), 0) + axis * (z / axis.z()) +
                              radius_m * (std::cos(t) * u + std::sin(t) * v) +
                              Eigen::Vector3d(noise(*rng), noise(*rng), noise(*rng));
    map->xyz.push_back(p);
    label.push_back(static_cast<double>(forestinv::SemanticClass::kTrunk));
    height.push_back(p.z());  // flat ground at z = 0
  }
}

const PointCloud& Map() {
  static const PointCloud map = [] {
    PointCloud m;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> jitter(-0.4, 0.4), radius(0.08, 0.25), lean(0, 10 * kPi / 180),
        azimuth(0, 2 * kPi), span(2 * kPi / 3, 2 * kPi);
    for (int gx = 0; gx < kGrid; ++gx) {
      for (int gy = 0; gy < kGrid; ++gy) {
        const int k = gx * kGrid + gy;
        const double r = radius(rng);
        const Eigen::Vector2d base(gx * kSpacingM + jitter(rng), gy * kSpacingM + jitter(rng));
        const double l = lean(rng), az = azimuth(rng);
        const Eigen::Vector3d axis(std::sin(l) * std::cos(az), std::sin(l) * std::sin(az), std::cos(l));
        const double start = azimuth(rng), arc = span(rng);
        if (k % 10 == 3) {
          // A touching pair: two stems sharing the point budget, surfaces 4 cm apart.
          const Eigen::Vector2d other = base + Eigen::Vector2d(2 * r + 0.04, 0);
          AddStem(&m, base, Eigen::Vector3d::UnitZ(), r, 0.5, 3.0, 0, 2 * kPi, kPointsPerStem / 2, &rng);
          AddStem(&m, other, Eigen::Vector3d::UnitZ(), r, 0.5, 3.0, 0, 2 * kPi, kPointsPerStem / 2, &rng);
        } else if (k % 10 == 7) {
          // Occluded between 1.0 and 1.6 m.
          AddStem(&m, base, axis, r, 0.5, 1.0, start, arc, kPointsPerStem / 4, &rng);
          AddStem(&m, base, axis, r, 1.6, 3.0, start, arc, kPointsPerStem - kPointsPerStem / 4, &rng);
        } else {
          AddStem(&m, base, axis, r, 0.5, 3.0, start, arc, kPointsPerStem, &rng);
        }
      }
    }
    return m;
  }();
  return map;
}

void BM_Dbscan(benchmark::State& state) {
  const PointCloud& map = Map();
  const forestinv::config::ClusterOptions o;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  int32_t clusters = 0;
  for (auto _ : state) {
    const trees::DbscanResult r = trees::Dbscan(map.xyz, o.eps_m, o.min_points);
    clusters = r.num_clusters;
    benchmark::DoNotOptimize(r.labels.data());
  }
  state.counters["points"] = static_cast<double>(map.size());
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(map.size()) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["clusters"] = clusters;
}
BENCHMARK(BM_Dbscan)->Arg(1)->Arg(2)->UseRealTime()->Iterations(3)->Unit(benchmark::kMillisecond);

void BM_ClusterStems(benchmark::State& state) {
  const PointCloud& map = Map();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  trees::StemClusterStats stats;
  for (auto _ : state) {
    const trees::StemClusterResult r = trees::ClusterStems(map, forestinv::config::ClusterOptions());
    stats = r.stats;
    benchmark::DoNotOptimize(r.point_tree_id.data());
  }
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(map.size()) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["stems"] = static_cast<double>(stats.stems);
  state.counters["true_stems"] = kGrid * kGrid + kGrid * kGrid / 10;
  state.counters["splits"] = static_cast<double>(stats.splits);
  state.counters["merges"] = static_cast<double>(stats.merges);
}
BENCHMARK(BM_ClusterStems)->Arg(1)->Arg(2)->UseRealTime()->Iterations(3)->Unit(benchmark::kMillisecond);

// Surveys longer and denser than the unit test's, one per scenario preset, each
// shortened to keep the benchmark to about a minute of simulation per preset.
struct Survey {
  const char* preset;
  std::vector<std::string> overrides;
};
const std::vector<Survey>& Surveys() {
  static const std::vector<Survey> surveys{
      {"demo-small", {"platform.duration_s=30"}},
      {"paper-birch-25m", {"platform.duration_s=40"}},
      {"slope-20deg", {"platform.duration_s=40"}},
      {"dense-conifer-understory", {"platform.duration_s=40", "scene.plot_size_x_m=20", "scene.plot_size_y_m=20"}},
      {"backpack-vlp16-transect", {"platform.duration_s=30"}},
  };
  return surveys;
}

// Recall: trees with visible_fraction ≥ 0.3 matched by exactly one stem within
// 0.3 m (at the base or at breast height); precision: stems matching any tree.
// Misses and false stems are listed on stderr.
void BM_SurveyAccuracy(benchmark::State& state) {
  namespace fs = std::filesystem;
  const Survey& survey = Surveys()[static_cast<size_t>(state.range(0))];
  state.SetLabel(survey.preset);
  const fs::path dir = fs::temp_directory_path() / ("forestinv_cluster_bench_" + std::to_string(::getpid()));
  std::vector<std::string> overrides = survey.overrides;
  overrides.push_back("run.threads=2");
  const auto config = forestinv::config::ResolveSections<forestinv::config::SimConfig>(
      forestinv::pipeline::FindSimPreset(survey.preset), overrides);
  forestinv::pipeline::Simulate(config, dir.string(), true);
  PointCloud map = forestinv::io::ReadPointCloud((dir / "truth_map.pcd").string());
  const auto truth = forestinv::pipeline::ReadTruthTrees((dir / "trees.csv").string());
  const forestinv::Raster dem = forestinv::io::ReadGeoTiff((dir / "dem.tif").string());
  fs::remove_all(dir);
  auto& height = map.AddField("height_m", forestinv::FieldType::kFloat32);
  for (size_t i = 0; i < map.size(); ++i) height[i] = map.xyz[i].z() - dem.Sample(map.xyz[i].x(), map.xyz[i].y());

  trees::StemClusterResult r;
  for (auto _ : state) r = trees::ClusterStems(map, forestinv::config::ClusterOptions());
  const auto distance = [](const trees::StemCluster& s, const forestinv::sim::TreeTruth& t) {
    const Eigen::Vector3d& d = s.axis_direction;
    const Eigen::Vector3d at_bh = s.base_xyz_m + d * ((t.breast_height_centre_m.z() - s.base_xyz_m.z()) / d.z());
    return std::min((s.base_xyz_m.head<2>() - Eigen::Vector2d(t.x_m, t.y_m)).norm(),
                    (at_bh - t.breast_height_centre_m).head<2>().norm());
  };
  int visible = 0, found = 0, true_stems = 0;
  for (const auto& t : truth) {
    if (t.visible_fraction < 0.3) continue;
    ++visible;
    int n = 0;
    for (const auto& s : r.stems) n += distance(s, t) <= 0.3;
    found += n == 1;
    if (n != 1) {
      std::fprintf(stderr, "%s: tree %d (%.2f, %.2f) dbh %.1f cm visible %.2f lean %.1f: %d stems\n",
                   survey.preset, t.tree_id, t.x_m, t.y_m, t.dbh_cm, t.visible_fraction, t.lean_deg, n);
    }
  }
  for (const auto& s : r.stems) {
    double nearest = 1e9;
    for (const auto& t : truth) nearest = std::min(nearest, distance(s, t));
    true_stems += nearest <= 0.3;
    if (nearest > 0.3) {
      std::fprintf(stderr, "%s: stem %d (%.2f, %.2f) %zu points, %.1f-%.1f m: nearest tree %.2f m\n",
                   survey.preset, s.tree_id, s.base_xyz_m.x(), s.base_xyz_m.y(), s.num_points, s.min_height_m,
                   s.max_height_m, nearest);
    }
  }
  state.counters["map_points"] = static_cast<double>(map.size());
  state.counters["trees_visible"] = visible;
  state.counters["stems"] = static_cast<double>(r.stems.size());
  state.counters["splits"] = static_cast<double>(r.stats.splits);
  state.counters["merges"] = static_cast<double>(r.stats.merges);
  state.counters["recall"] = visible ? static_cast<double>(found) / visible : 0.0;
  state.counters["precision"] = r.stems.empty() ? 0.0 : static_cast<double>(true_stems) / r.stems.size();
}
BENCHMARK(BM_SurveyAccuracy)->DenseRange(0, 4)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
