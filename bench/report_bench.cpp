// Report products for a 100 × 100 m plot: 500 synthetic trees (DBH 8–60 cm,
// heights on a Näslund-type curve, 8 % flagged, 1 % failed) and a 200 × 200
// DEM of 0.5 m cells with its hillshade. Times BuildReport (every product:
// trees.csv, trees.geojson, plot summary, DBH classes, summary.json, three
// PNG charts, report.html) on 1 and 2 threads, and each product alone.
// With FORESTINV_REPORT_BENCH_OUT=<folder> the products are also written there
// to be looked at.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

#include "forestinv/dem/hillshade.hpp"
#include "forestinv/report/charts.hpp"
#include "forestinv/report/html_report.hpp"
#include "forestinv/report/report_products.hpp"
#include "forestinv/report/stem_map.hpp"

namespace {

namespace report = forestinv::report;

constexpr int kTrees = 500;
constexpr int kDemCells = 200;
constexpr double kCellM = 0.5;

const report::ReportInputs& Inputs() {
  static const report::ReportInputs in = [] {
    report::ReportInputs r;
    // A slope of 10 % to the east with 2 m rolling relief, a nodata corner.
    r.dem = forestinv::Raster(kDemCells, kDemCells, 0, kDemCells * kCellM, kCellM, 0.0f);
    for (int row = 0; row < kDemCells; ++row) {
      for (int col = 0; col < kDemCells; ++col) {
        const double x = r.dem.CellCentreX(col), y = r.dem.CellCentreY(row);
        r.dem.At(row, col) = static_cast<float>(300 + 0.1 * x + std::sin(x / 9) * std::cos(y / 13) * 2);
        if (row + col < 30) r.dem.At(row, col) = r.dem.nodata;
      }
    }
    r.hillshade = forestinv::dem::Hillshade(r.dem);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    std::lognormal_distribution<double> dbh(std::log(24.0), 0.4);
    for (int i = 0; i < kTrees; ++i) {
      report::TreeRow t;
      t.tree_id = i;
      t.x_m = 2 + 96 * u(rng);
      t.y_m = 2 + 96 * u(rng);
      t.z_base_m = r.dem.Sample(t.x_m, t.y_m);
      t.dbh_cm = std::min(60.0, std::max(8.0, dbh(rng)));
      // Näslund: h = 1.3 + (d / (a + b d))², with noise.
      t.height_m = 1.3 + std::pow(t.dbh_cm / (1.8 + 0.19 * t.dbh_cm), 2) + 1.5 * (u(rng) - 0.5);
      t.basal_area_m2 = report::BasalAreaM2(t.dbh_cm);
      t.fit_rmse_cm = 0.3 + 0.4 * u(rng);
      t.arc_coverage_deg = 150 + 210 * u(rng);
      t.n_points = 200 + static_cast<int>(2000 * u(rng));
      t.quality = "ok";
      const double q = u(rng);
      if (q < 0.01) {
        t.quality = "no_convergence";
        t.quality_reason = "no DBH slice gave a circle";
        t.dbh_cm = t.basal_area_m2 = t.fit_rmse_cm = NAN;
      } else if (q < 0.09) {
        t.quality = "partial_arc";
        t.quality_reason = "inliers span 95 deg (min_arc_coverage_deg 120)";
        t.arc_coverage_deg = 95;
      }
      r.trees.push_back(t);
    }
    r.run_info["Timings (s)"] = {
        {"odometry", 41.2}, {"segment", 12.5}, {"normalize-dem", 1.1}, {"cluster", 0.8}, {"fit-dbh", 1.9}};
    return r;
  }();
  return in;
}

void WriteIfAsked(const report::ReportProducts& p) {
  const char* dir = std::getenv("FORESTINV_REPORT_BENCH_OUT");
  if (dir == nullptr) return;
  auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(std::string(dir) + "/" + name, std::ios::binary) << bytes;
  };
  auto bytes = [](const std::vector<uint8_t>& b) { return std::string(b.begin(), b.end()); };
  write("trees.csv", p.trees_csv);
  write("trees.geojson", p.trees_geojson);
  write("plot_summary.csv", p.plot_summary_csv);
  write("dbh_classes.csv", p.dbh_classes_csv);
  write("summary.json", p.summary_json.dump(2));
  write("stem_map.png", bytes(p.stem_map_png));
  write("dbh_histogram.png", bytes(p.dbh_histogram_png));
  write("height_dbh.png", bytes(p.height_dbh_png));
  write("report.html", p.report_html);
}

void BM_BuildReport(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                              static_cast<size_t>(state.range(0)));
  const report::ReportInputs& in = Inputs();
  const forestinv::config::ReportOptions options;
  report::ReportProducts p;
  for (auto _ : state) {
    p = report::BuildReport(in, options);
    benchmark::DoNotOptimize(p.report_html.data());
  }
  state.counters["html_kB"] = p.report_html.size() / 1e3;
  state.counters["stem_map_kB"] = p.stem_map_png.size() / 1e3;
  state.counters["stems_per_ha"] = p.stats.stems_per_ha;
  if (state.range(0) == 1) WriteIfAsked(p);
}
BENCHMARK(BM_BuildReport)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StemMap(benchmark::State& state) {
  const report::ReportInputs& in = Inputs();
  const report::PlotArea area = report::ResolvePlotArea({}, report::CoverageCorners(in.dem));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        report::StemMapPng(in.trees, in.dem, in.hillshade, area.polygon_m, static_cast<int>(state.range(0))));
  }
}
BENCHMARK(BM_StemMap)->Arg(1000)->Arg(2000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Charts(benchmark::State& state) {
  const report::ReportInputs& in = Inputs();
  const report::PlotStats stats =
      report::ComputePlotStats(in.trees, report::ResolvePlotArea({}, report::CoverageCorners(in.dem)),
                               forestinv::config::ReportOptions{});
  for (auto _ : state) {
    benchmark::DoNotOptimize(report::DbhHistogramPng(stats));
    benchmark::DoNotOptimize(report::HeightDbhScatterPng(in.trees));
  }
}
BENCHMARK(BM_Charts)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TablesAndStats(benchmark::State& state) {
  const report::ReportInputs& in = Inputs();
  for (auto _ : state) {
    const report::PlotStats stats =
        report::ComputePlotStats(in.trees, report::ResolvePlotArea({}, report::CoverageCorners(in.dem)),
                                 forestinv::config::ReportOptions{});
    benchmark::DoNotOptimize(report::TreesCsv(in.trees));
    benchmark::DoNotOptimize(report::TreesGeoJson(in.trees));
    benchmark::DoNotOptimize(report::PlotSummaryJson(stats));
  }
}
BENCHMARK(BM_TablesAndStats)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
