// Speed of the range-image network on MID360 scans (simulated demo-small,
// ~20 k points each): the whole per-scan labelling (projection, network,
// kNN back-projection) on 1 and 2 threads, in ms per scan and scans/s. Uses
// the shipped models/mid360.pt, or a freshly initialised network of the same
// shape when it is absent (the time does not depend on the weights).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/io/survey_reader.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "forestinv/segment/range_segmenter.hpp"

namespace {

namespace fs = std::filesystem;
namespace segment = forestinv::segment;

struct Fixture {
  std::vector<forestinv::PointCloud> scans;
  std::string model;
};

const Fixture& Data() {
  static const Fixture f = [] {
    Fixture out;
    const fs::path dir = fs::temp_directory_path() / ("forestinv_network_bench_" + std::to_string(getpid()));
    namespace cfg = forestinv::config;
    forestinv::pipeline::Simulate(
        cfg::ResolveSections<cfg::SimConfig>(forestinv::pipeline::FindSimPreset("demo-small"),
                                             {"platform.duration_s=6", "platform.still_start_s=1",
                                              "run.write_truth_map=false"}),
        (dir / "sim").string(), false);
    forestinv::config::InputOptions input;
    input.imu_topic = "none";
    auto reader = forestinv::io::OpenSurvey((dir / "sim" / "survey.bag").string(), input);
    forestinv::io::LogMessage m;
    while (reader->Next(&m)) {
      if (m.kind == forestinv::io::LogMessage::Kind::kScan) out.scans.push_back(m.scan.cloud);
    }
    const fs::path shipped = fs::path(FORESTINV_SOURCE_DIR) / "models" / "mid360.pt";
    if (fs::exists(shipped)) {
      out.model = shipped.string();
    } else {
      out.model = (dir / "initial.pt").string();
      segment::RangeModelMeta meta;
      meta.sensor = "mid360";
      segment::WriteInitialModel(out.model, meta, 1);
      std::printf("models/mid360.pt absent: timing a freshly initialised network of the same shape\n");
    }
    return out;
  }();
  return f;
}

void BM_LabelScan(benchmark::State& state) {
  const Fixture& f = Data();
  const int threads = static_cast<int>(state.range(0));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  segment::RangeSegmenterOptions options;
  options.threads = threads;
  const segment::RangeSegmenter segmenter(f.model, options);
  size_t k = 0, points = 0;
  for (int i = 0; i < 3; ++i) segmenter.Label(f.scans[static_cast<size_t>(i) % f.scans.size()]);  // warm-up
  for (auto _ : state) {
    const auto& scan = f.scans[k++ % f.scans.size()];
    points += scan.size();
    benchmark::DoNotOptimize(segmenter.Label(scan).label.data());
  }
  state.counters["points_per_scan"] = static_cast<double>(points) / static_cast<double>(state.iterations());
  state.counters["scans_per_s"] = benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
  std::printf("%d thread(s): network %s (%s)\n", threads, segmenter.meta().spec.Describe().c_str(), f.model.c_str());
}
BENCHMARK(BM_LabelScan)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
