// Wall time of the four inventory stages on a simulated 25 × 25 m plot map,
// run as the CLI runs them (pipeline::Runner, each stage reading and writing
// the work directory): normalize-dem → cluster → fit-dbh → report, on 2 and
// on 1 thread (general.threads). Issue 6's bar: the four together under 10 s.
//
// The map is paper-birch-25m (seed 5: 28 birches, DBH 14–33 cm, MID360 on a
// vehicle driving a loop 2 m inside the plot edge), shortened from 180 s to
// 30 s: the sensor's 40 m reach sees every stem of the plot from the first
// side of the loop (each over 44–94 % of its girth), and the simulation stays
// near a minute. FORESTINV_BENCH_SIM_S overrides the duration (180 = the full
// preset: ~6 × the points). The map is the simulator's truth_map.pcd, so
// segment takes its labels from the cloud; it runs once, outside the timing.
//
// Figures: wall and process CPU seconds per stage and in total (mean over the
// iterations), points in the map, trees measured and how many of them fit
// "ok", and the load average (the machine may be shared: on a loaded machine
// the CPU seconds are the better guide to the wall time of an idle one).
// Like the CLI (app/huge_pages.hpp), the bench re-executes itself once with
// GLIBC_TUNABLES=glibc.malloc.hugetlb=1, so it times what `forestinv run`
// does (without it the stages take about twice as long: page faults);
// FORESTINV_BENCH_NO_HUGETLB=1 keeps the plain allocator.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "forestinv/config/config.hpp"
#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/core/logging.hpp"
#include "forestinv/pipeline/manifest.hpp"
#include "forestinv/pipeline/runner.hpp"
#include "forestinv/pipeline/simulate.hpp"
#include "forestinv/pipeline/stages.hpp"

namespace {

namespace fs = std::filesystem;
namespace pipeline = forestinv::pipeline;
namespace config = forestinv::config;

const std::vector<std::string> kTimedStages = {"normalize-dem", "cluster", "fit-dbh", "report"};

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

double ProcessCpuS() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double SimDurationS() {
  const char* env = std::getenv("FORESTINV_BENCH_SIM_S");
  return env != nullptr ? std::atof(env) : 30.0;
}

// The simulated plot and a work directory whose segment stage is done.
class Plot {
 public:
  Plot() : dir_(fs::temp_directory_path() / ("forestinv_inventory_bench_" + std::to_string(getpid()))) {
    forestinv::InitLogging("warn", true);  // the runner's per-stage info lines would drown the table
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    std::printf("load average at start (1, 5, 15 min): %s on %u cores; GLIBC_TUNABLES=%s\n",
                LoadAverage().c_str(), static_cast<unsigned>(sysconf(_SC_NPROCESSORS_ONLN)),
                tunables != nullptr ? tunables : "(unset)");
    const double duration_s = SimDurationS();
    const auto start = std::chrono::steady_clock::now();
    const pipeline::SimulateResult sim = pipeline::Simulate(
        config::ResolveSections<config::SimConfig>(
            pipeline::FindSimPreset("paper-birch-25m"),
            {"run.seed=5", "run.threads=2", "platform.duration_s=" + std::to_string(duration_s)}),
        (dir_ / "sim").string(), false);
    const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    pipeline::RunRequest request;
    request.work_dir = work_dir();
    request.log_path = (dir_ / "sim" / "truth_map.pcd").string();
    request.to = "segment";
    pipeline::Runner(pipeline::Stages(), config::ResolveConfig("", {"general.threads=2"})).Run(request);
    const pipeline::Manifest m = pipeline::Manifest::Load(work_dir() + "/manifest.json");
    points_ = m.stages.at("segment").metrics.at("points").get<int64_t>();
    std::printf("simulated %.0f s of survey in %.1f s: %d trees, %lld points in the map (%s)\n",
                sim.survey_duration_s, sim_s, sim.trees, static_cast<long long>(points_),
                m.stages.at("segment").metrics.at("labels_from").get<std::string>().c_str());
  }
  ~Plot() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Plot(const Plot&) = delete;
  Plot& operator=(const Plot&) = delete;

  std::string work_dir() const { return (dir_ / "work").string(); }
  int64_t points() const { return points_; }

 private:
  fs::path dir_;
  int64_t points_ = 0;
};

const Plot& ThePlot() {
  static const Plot plot;
  return plot;
}

void BM_InventoryStages(benchmark::State& state) {
  const Plot& plot = ThePlot();
  const int threads = static_cast<int>(state.range(0));
  const config::Config cfg = config::ResolveConfig("", {"general.threads=" + std::to_string(threads)});
  const pipeline::Runner runner(pipeline::Stages(), cfg);
  std::map<std::string, double> stage_s, stage_cpu_s;
  double total_s = 0, total_cpu_s = 0;
  for (auto _ : state) {
    for (const std::string& stage : kTimedStages) {
      pipeline::RunRequest request;
      request.work_dir = plot.work_dir();
      request.from = request.to = stage;
      request.force = true;
      const auto start = std::chrono::steady_clock::now();
      const double cpu_start = ProcessCpuS();
      const pipeline::RunReport report = runner.Run(request);
      const double cpu = ProcessCpuS() - cpu_start;
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (report.ran != std::vector<std::string>{stage}) {
        state.SkipWithError(("stage " + stage + " did not run").c_str());
        return;
      }
      stage_s[stage] += s;
      stage_cpu_s[stage] += cpu;
      total_s += s;
      total_cpu_s += cpu;
    }
  }
  const double n = static_cast<double>(state.iterations());
  const pipeline::Manifest m = pipeline::Manifest::Load(plot.work_dir() + "/manifest.json");
  const auto& fit = m.stages.at("fit-dbh").metrics;
  const int trees = fit.at("trees").get<int>();
  const int ok = fit.at("quality").value("ok", 0);
  std::printf("%d thread(s), %lld points:", threads, static_cast<long long>(plot.points()));
  for (const std::string& stage : kTimedStages) {
    std::printf(" %s %.2f s (%.2f CPU-s),", stage.c_str(), stage_s[stage] / n, stage_cpu_s[stage] / n);
    state.counters[stage + "_s"] = stage_s[stage] / n;
  }
  std::printf(" total %.2f s (%.2f CPU-s; bar: 10 s); %d trees, %d ok; load now %s\n", total_s / n,
              total_cpu_s / n, trees, ok, LoadAverage().c_str());
  state.counters["total_s"] = total_s / n;
  state.counters["total_cpu_s"] = total_cpu_s / n;
  state.counters["points"] = static_cast<double>(plot.points());
  state.counters["trees"] = trees;
  state.counters["trees_ok"] = ok;
}
BENCHMARK(BM_InventoryStages)
    ->ArgName("threads")
    ->Arg(2)
    ->Arg(1)
    ->Iterations(2)
    ->UseRealTime()
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kSecond);

// Re-executes once with transparent huge pages for malloc, as the CLI does;
// returns only when it did not (already set, opted out, or exec failed).
void ReexecWithHugePages(char** argv) {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (std::getenv("FORESTINV_BENCH_NO_HUGETLB") != nullptr) return;
  if (tunables != nullptr && std::strstr(tunables, "glibc.malloc.hugetlb") != nullptr) return;
  std::string value = "glibc.malloc.hugetlb=1";
  if (tunables != nullptr && *tunables != '\0') value = std::string(tunables) + ":" + value;
  setenv("GLIBC_TUNABLES", value.c_str(), 1);
  execv("/proc/self/exe", argv);
}

}  // namespace

int main(int argc, char** argv) {
  ReexecWithHugePages(argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
