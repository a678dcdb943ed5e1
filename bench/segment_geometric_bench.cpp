// Throughput of the geometric segmenter on a simulated map: demo-small's
// birch plot, 24 s of MID360 at 100 k points/s (~2 M points, the truth map
// without its labels), on 1 and 2 threads. Figures: ms per run (the time
// column), points/s, and the IoUs against the truth labels, so a faster
// variant that labels worse shows it.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/eval/segmentation_metrics.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "forestinv/segment/geometric_segmenter.hpp"

namespace {

using forestinv::PointCloud;
namespace segment = forestinv::segment;

struct Map {
  PointCloud cloud;
  std::vector<uint8_t> truth;
};

const Map& SimulatedMap() {
  static const Map map = [] {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("forestinv_segment_bench_" + std::to_string(getpid()));
    namespace cfg = forestinv::config;
    forestinv::pipeline::Simulate(
        cfg::ResolveSections<cfg::SimConfig>(forestinv::pipeline::FindSimPreset("demo-small"),
                                             {"scene.margin_m=4", "platform.duration_s=24", "platform.still_start_s=1",
                                              "sensor.points_per_second=100000"}),
        (dir / "sim").string(), false);
    Map m;
    m.cloud = forestinv::io::ReadPointCloud((dir / "sim" / "truth_map.pcd").string());
    std::filesystem::remove_all(dir);
    const auto& label = m.cloud.Field("label");
    m.truth.assign(label.begin(), label.end());
    m.cloud.RemoveField("label");
    m.cloud.RemoveField("tree_id");
    return m;
  }();
  return map;
}

void BM_SegmentGeometric(benchmark::State& state) {
  const Map& map = SimulatedMap();
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  const forestinv::config::SegmentOptions options;
  std::vector<uint8_t> labels;
  segment::SegmentStats stats;
  for (auto _ : state) {
    labels = segment::SegmentGeometric(map.cloud, options, &stats);
    benchmark::DoNotOptimize(labels.data());
  }
  const auto m = forestinv::eval::EvaluateSegmentation(map.truth, labels);
  state.counters["points"] = static_cast<double>(map.cloud.size());
  state.counters["points_per_s"] =
      benchmark::Counter(static_cast<double>(map.cloud.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["ground_iou"] = m.iou[1];
  state.counters["trunk_iou"] = m.iou[2];
  state.counters["foliage_iou"] = m.iou[3];
  state.counters["other_iou"] = m.iou[4];
  std::printf(
      "%d threads, %zu points: ground %.3f s, voxels %.3f s, features %.3f s, trunk %.3f s, labels %.3f s, "
      "stem tracking %.3f s (%zu stems, %zu points made trunk), debris %.3f s (%zu pieces, %zu points made other)\n",
      static_cast<int>(state.range(0)), map.cloud.size(), stats.ground_s, stats.voxels_s, stats.features_s,
      stats.trunk_s, stats.labels_s, stats.tracking_s, stats.tracked_stems, stats.tracked_points, stats.debris_s,
      stats.debris_pieces, stats.debris_points);
}
BENCHMARK(BM_SegmentGeometric)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
