// The odometry map's per-frame work two ways, on a synthetic stream of frames
// (each 4000 new points around a position moving 0.3 m per frame through a
// 40 × 40 × 8 m volume, then 4000 five-nearest queries, as a scan-to-map
// registration makes):
//   incremental — the ikd-tree: insert the frame's points, query;
//   static      — rebuild a balanced k-d tree of the whole map every frame
//                 (IkdTree::Build: median splits, the same search code), query.
// Both print ms per frame at the end of the stream (counter ms_per_frame) and
// the map size reached.
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>
#include <vector>

#include "forestinv/odometry/ikd_tree.hpp"

namespace {

using forestinv::odometry::IkdNeighbour;
using forestinv::odometry::IkdTree;

constexpr int kFrames = 60;
constexpr int kPointsPerFrame = 4000;

struct Frame {
  std::vector<Eigen::Vector3f> points, queries;
  std::vector<uint32_t> tags;
};

std::vector<Frame> MakeFrames() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Frame> frames(kFrames);
  uint32_t tag = 0;
  for (int f = 0; f < kFrames; ++f) {
    const Eigen::Vector3f centre(-20.0f + 0.3f * f, 0.0f, 0.0f);
    for (int i = 0; i < kPointsPerFrame; ++i) {
      frames[f].points.push_back(centre + Eigen::Vector3f(20 * u(rng), 20 * u(rng), 4 * u(rng)));
      frames[f].tags.push_back(tag++);
      frames[f].queries.push_back(centre + Eigen::Vector3f(20 * u(rng), 20 * u(rng), 4 * u(rng)));
    }
  }
  return frames;
}

double QueryAll(const IkdTree& tree, const Frame& frame) {
  std::vector<IkdNeighbour> found;
  double sum = 0;
  for (const auto& q : frame.queries) {
    tree.KNearest(q, 5, &found);
    sum += found.empty() ? 0.0 : found.back().squared_distance_m2;
  }
  return sum;
}

// Runs the stream; the last 10 frames' mean time is the steady-state figure.
template <class PerFrame>
void RunStream(benchmark::State& state, PerFrame&& per_frame) {
  const auto frames = MakeFrames();
  double last_ms = 0;
  size_t map_points = 0;
  for (auto _ : state) {
    IkdTree tree;
    std::vector<Eigen::Vector3f> all;
    double tail_s = 0;
    for (int f = 0; f < kFrames; ++f) {
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(per_frame(tree, all, frames[f]));
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (f >= kFrames - 10) tail_s += s;
    }
    last_ms = tail_s / 10 * 1e3;
    map_points = tree.size();
  }
  state.counters["ms_per_frame"] = last_ms;
  state.counters["map_points"] = static_cast<double>(map_points);
}

void BM_IncrementalInsertAndQuery(benchmark::State& state) {
  RunStream(state, [](IkdTree& tree, std::vector<Eigen::Vector3f>&, const Frame& frame) {
    for (size_t i = 0; i < frame.points.size(); ++i) tree.Insert(frame.points[i], frame.tags[i]);
    return QueryAll(tree, frame);
  });
}

void BM_StaticRebuildAndQuery(benchmark::State& state) {
  RunStream(state, [](IkdTree& tree, std::vector<Eigen::Vector3f>& all, const Frame& frame) {
    all.insert(all.end(), frame.points.begin(), frame.points.end());
    tree.Build(all);
    return QueryAll(tree, frame);
  });
}

void BM_IncrementalDownsampledInsertAndQuery(benchmark::State& state) {
  RunStream(state, [](IkdTree& tree, std::vector<Eigen::Vector3f>&, const Frame& frame) {
    tree.InsertDownsampled(frame.points, frame.tags, 0.2);
    return QueryAll(tree, frame);
  });
}

BENCHMARK(BM_IncrementalInsertAndQuery)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_StaticRebuildAndQuery)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_IncrementalDownsampledInsertAndQuery)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
