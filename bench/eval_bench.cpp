// Evaluation speed: inventory matching of 5000 trees (sparse optimal
// assignment within 0.5 m), a dense 500 × 500 assignment, and ATE/RPE on a
// 100k-pose trajectory (association with interpolation, Umeyama, statistics).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "forestinv/eval/assignment.hpp"
#include "forestinv/eval/inventory_match.hpp"
#include "forestinv/eval/trajectory_metrics.hpp"

namespace {

using namespace forestinv::eval;

// A 100 × 100 m plot at 5000 trees/ha with Poisson positions (clumps and
// close pairs included), estimates within ±0.2 m, 5 % missed, 3 % false alarms.
void MakePlot(std::vector<EstimatedTree>* est, std::vector<TruthTree>* truth) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> pos(0, 100), jitter(-0.2, 0.2), dbh(7, 60), u(0, 1);
  for (int i = 0; i < 5000; ++i) {
    TruthTree t;
    t.tree_id = i;
    t.x_m = pos(rng);
    t.y_m = pos(rng);
    t.dbh_cm = dbh(rng);
    t.height_m = 20;
    truth->push_back(t);
    if (u(rng) < 0.05) continue;
    EstimatedTree e;
    e.tree_id = i;
    e.x_m = t.x_m + jitter(rng);
    e.y_m = t.y_m + jitter(rng);
    e.dbh_cm = t.dbh_cm + jitter(rng);
    e.height_m = 20 + jitter(rng);
    est->push_back(e);
  }
  for (int i = 0; i < 150; ++i) {
    EstimatedTree e;
    e.tree_id = 10000 + i;
    e.x_m = pos(rng);
    e.y_m = pos(rng);
    e.dbh_cm = dbh(rng);
    est->push_back(e);
  }
}

void BM_MatchInventory5000(benchmark::State& state) {
  std::vector<EstimatedTree> est;
  std::vector<TruthTree> truth;
  MakePlot(&est, &truth);
  InventoryMetrics m;
  for (auto _ : state) {
    m = MatchInventory(est, truth).metrics;
    benchmark::DoNotOptimize(m);
  }
  state.counters["truth"] = static_cast<double>(truth.size());
  state.counters["estimated"] = static_cast<double>(est.size());
  state.counters["recall"] = m.recall;
  state.counters["precision"] = m.precision;
}
BENCHMARK(BM_MatchInventory5000)->Unit(benchmark::kMillisecond);

void BM_DenseAssignment(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> cost(0, 1);
  Eigen::MatrixXd c(n, n);
  for (int r = 0; r < n; ++r) {
    for (int k = 0; k < n; ++k) c(r, k) = cost(rng);
  }
  for (auto _ : state) benchmark::DoNotOptimize(SolveAssignment(c).total_cost);
}
BENCHMARK(BM_DenseAssignment)->Arg(100)->Arg(500)->Unit(benchmark::kMillisecond);

void BM_Ate100k(benchmark::State& state) {
  // 100k poses at 100 Hz along a wavy 1000 s survey; the estimate at 10 Hz
  // offset stamps would be the usual case, here every pose is evaluated.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.02);
  std::vector<TimedPose> truth, est;
  const Eigen::Isometry3d est_from_truth =
      Eigen::Translation3d(5, -3, 1) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ());
  for (int k = 0; k < 100000; ++k) {
    const double t = k * 0.01;
    TimedPose p;
    p.stamp_ns = static_cast<int64_t>(k) * 10'000'000;
    p.world_from_body = Eigen::Translation3d(t, 10 * std::sin(t / 20), 0.5 * std::sin(t / 7)) *
                        Eigen::AngleAxisd(std::atan2(0.5 * std::cos(t / 20), 1), Eigen::Vector3d::UnitZ());
    truth.push_back(p);
    TimedPose e = p;
    e.stamp_ns += 5'000'000;  // between truth stamps: interpolated
    e.world_from_body = est_from_truth * p.world_from_body;
    e.world_from_body.translation() += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    est.push_back(e);
  }
  TrajectoryMetrics m;
  for (auto _ : state) {
    m = EvaluateTrajectory(est, truth);
    benchmark::DoNotOptimize(m);
  }
  state.counters["poses"] = static_cast<double>(m.num_associated);
  state.counters["ate_rmse_m"] = m.ate_translation_m.rmse;
  state.counters["rpe_segments"] = static_cast<double>(m.rpe_segments);
}
BENCHMARK(BM_Ate100k)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
