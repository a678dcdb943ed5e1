// The odometry's speed and accuracy on a simulated paper-birch-25m survey
// (MID360 at its datasheet 200k points/s on a small vehicle, a 30 s stretch
// of the loop): ms per scan (median, p95, max), real-time factor, and the ATE
// RMSE / max after a rigid alignment against the simulator's truth poses.
// Threads: 1 and 2 (the result is the same; only the time changes).
// FORESTINV_BENCH_DURATION_S=180 runs the whole 3-minute loop instead.
//
// Measured 2026-12-13 on the shared 2-core machine (other builds running, so
// wall times are pessimistic), after the plane-reuse and kNN changes:
//   30 s:  300 scans, 14.4 m, ATE RMSE 1.62 cm, max 3.14 cm; 36 ms/scan median
//          on 1 thread, 26 ms on 2 (p95 45 / 38 ms), 2.6× / 3.4× real time.
//   180 s: 1800 scans, 104 m, ATE RMSE 3.88 cm, max 6.28 cm (no loop closure
//          yet); ~30 ms CPU per scan, wall time dominated by the machine's load.
// With the back-end (loop closure + pose graph), 2026-12-13 evening:
//   180 s: 125 keyframes, 24 loop candidates, 24 closed (largest keyframe
//          correction 3.2 cm); ATE RMSE 3.88 -> 3.65 cm, max 6.2 cm. What is
//          left is not drift: a Sim(3) alignment finds a 0.37 % scale
//          difference to the truth (ATE 0.73 cm after it), also LiDAR-only
//          (0.44 %), so it comes from the LiDAR geometry, not the IMU; loops
//          cannot remove a scale. ~76 ms CPU per scan on the loaded machine.
//   56 s on a 14 m plot at 1 m/s (the CTest loop survey): 44 loops closed,
//          ATE RMSE 1.52 -> 1.42 cm, max 3.1 cm.
// 2026-12-20, `forestinv odometry` on the 30 s survey, 1 thread, perf: kNN
// 43 %, the downsampled map insertion's box searches 18 %, the output voxel
// map's std::unordered_map 8.5 %, 3×3 eigen solver 4 %: 34.2 ms/scan mean.
// After skipping insertions whose voxel already holds a more central
// registration neighbour (FAST-LIO2), an open-addressing output map and the
// closed-form 3×3 solver: 29.2 ms/scan (CPU 10.9 → 8.9 s), same trajectory;
// kNN is then 57 % of the time (~1 search of ~5.7k points per scan, ~2.5 µs
// each: cache misses in a tree whose inserted nodes are scattered). The
// splitting-plane test before a child's box: 24.8 ms/scan. Compacting the
// tree (a whole rebuild in depth-first order each time it has grown 25 %):
// 19.3 ms/scan, CPU 6.0 s for the 30 s survey. Outputs identical throughout.
// 2026-12-22, this bench, with the 0.05 m map and 4-neighbour planes (a niced
// fuzzer on one core): 30 s: ATE RMSE 0.39 cm, max 0.80 cm (0.1 m map: ~0.6 /
// 1.3); 17.6 ms/scan median on 1 thread, 13.5 ms on 2 (p95 37 / 35 ms), 4.5× /
// 5.6× real time.
// 2026-12-22 evening, after the ikd-tree's cube index (no box search per
// insertion), compaction by renumbering (no whole rebuild), radix-sorted voxel
// centroids, shared loop targets, a 0.2 m loop source and one loop candidate
// per 3 m: `forestinv odometry` on the whole 180 s survey (demo seed, quiet
// machine, 2 threads): front-end 22.5 s (was 28.7), 10.4 ms/scan median, p95
// 15.7; back-end 1.4 s (was ~4.5; 9 loops instead of 24, ATE 0.77 cm either
// way). One thread, share of CPU: kNN 53 % (a node's first load is half of
// it: memory latency), the tree's insert/delete/rebuild ~15 %. This bench was
// not rerun (a fuzzer held the other core).
// 2026-12-24, a 60 s survey at FORESTINV_BENCH_POINTS_PER_SECOND=550000 (20.6k points per scan,
// ~10k voxel centroids), quiet machine: all centroids 33.6 / 20.7 ms per scan median on 1 / 2
// threads, ATE 0.42 cm, 2.0× / 2.9× real time; FORESTINV_BENCH_MAX_REGISTRATION_POINTS=4000
// 18.0 / 9.7 ms, ATE 0.49 cm, 3.4× / 4.9×, and with the read-ahead thread 9.9 ms, 6.2×, peak 0.59 GB.
// 2026-12-24 (session 13), the ikd-tree's insert walking one node per level
// (the sibling's counts derived, the box grown by the point), replaced points
// deleted by walking the splits instead of a box search, and compaction in
// place: 30 s datasheet survey, 2 threads, median 11.2 -> 10.9 ms, p95 33.4 ->
// 24.6 ms, 6.2x -> 7.0x real time; the 20.6k-point survey 20.4 -> 18.8 ms
// median (map insertion 14.5 -> 10.6 ms mean per scan), 3.4x -> 3.9x; ATE
// unchanged to the last digit on both.
// 2026-12-24 (session 14), the registration map as 8 m tiles of ikd-trees
// (tiled_map.hpp: a scan's insertions a tile per task), the registration's
// searches interleaved eight at a time with prefetch, and the output voxel
// map's slots read ahead: 20.6k-point survey, 1 / 2 threads, median 32.5 /
// 20.1 -> 30.5 / 17.5 ms, 2.56x / 3.75x -> 2.84x / 4.7x real time (map
// insertion 11.7 -> 7.0 ms mean per scan on 2 threads, registration 12.0 ->
// 10.9 ms); 30 s datasheet survey median 10.9 -> 10.4 ms, p95 24.6 -> 16.0 ms,
// 7.0x -> 8.4x; ATE unchanged to the last digit on both. Tried and dropped:
// Morton-ordered scan centroids, 64-byte aligned nodes, prefetching the near
// child only, read-ahead of the insert walks, THP-backed map arrays (+5 %
// on 2 threads, -3 % on 1, +100 MB). A search still looks at ~40 nodes.
// 2026-12-25, ikd-tree buckets (up to 32 points at the bottom of the tree,
// searched side by side; a search now looks at ~17 nodes and ~2.6 buckets),
// in-place replacement of a cube's point, and the output map's data in chunks
// with its slot table on huge pages: 20.6k-point survey, 1 / 2 threads,
// median 32.8 / 16.4 -> 22.9 / 13.3 ms (measured the same day), p95 ~31 ->
// 21 ms on 2 threads, 2.8x / 4.8x -> 3.8x / 6.5x real time, peak 720 -> 600
// MB; the 30 s datasheet survey 10.4 -> 7.3 ms, 8.4x -> 12.5x; ATE unchanged
// to the last digit on both. Tried and dropped: seeding each search's bound
// with the previous query's neighbours (no fewer looks), balance_alpha 0.6
// (searches faster, inserts slower: even), 4 or 16 interleaved walks instead
// of 8 (the same), the output map's Add deferred beside the next scan's
// registration (+1 % on 2 threads, -3 % on 1).
// 2026-12-25 (session 16), a scan's map updates made while the next scan is
// prepared, the cube slots prefetched on insertion, the output map's slot
// table up to 3/4 full (was 1/2), the keyframe clouds spilled to a file as
// 16-bit coordinates and each thread's search lists reused: 20.6k-point
// survey, 2 threads, median 12.8-13.3 -> 11.5-12.3 ms (the VM drifted within
// that over the day; A/B runs each showed their 1-3 %), 6.0x -> 6.4-6.9x real
// time, peak 0.61-0.66 -> 0.45-0.50 GB; 1 thread 22.9 -> 21.7 ms;
// FORESTINV_BENCH_MAX_REGISTRATION_POINTS=4000 6.4 ms, 10-11x; the 30 s
// datasheet survey 7.3 -> 6.5-6.8 ms, 12.4-13.0x; ATE unchanged to the last
// digit on all three. Tried and dropped: the bucket's distances computed first without
// branches, then offered (the same), 4 m tiles instead of 8 (the same).
// 2026-12-25 (session 17), odometry.max_registration_points 7000 by default
// (the 20k survey's ~10k centroids capped; the datasheet survey's scans have
// fewer), the allocator kept from faulting pages in, the output map in float
// and voxel centroids on both threads: 20k survey median 11.7 -> 8.7-9.1 ms,
// 9.3x real time, ATE 0.417 -> 0.436 cm (FORESTINV_BENCH_MAX_REGISTRATION_POINTS=0
// registers every centroid).
// 2026-12-25 (session 18), the deskew without matrices (each IMU sample's
// motion premultiplied by the end pose), plane fits by Newton's method on the
// characteristic cubic, points whose neighbourhood the map already samples
// densely left out of it (odometry.map_dense_radius_m 0.075) and the output
// map's table grown on both threads: 20k survey, 2 threads, A/B back to back,
// median 9.2-9.4 -> 7.75-7.95 ms, 8.6-8.9x -> 10.0-10.1x real time, ATE 0.436
// -> 0.440 cm (the map rule; the rest left the trajectory to the last digit).
// Tried and dropped: the two maps' updates and the next scan's preparation
// as one three-way invoke (no change), the keyframe cloud's centroids summed
// scan by scan in a hash (median 9.0 -> 9.6 ms: a cache miss per point where
// one sort per keyframe had none), the tiles' insertions on one thread (9.0
// -> 10.1 ms), max_registration_points 6000 / 5000 (9.7x / 10.9x but ATE
// 0.455 / 0.468 cm, and the datasheet survey's scans capped too), and
// map_dense_radius_m 0.1 (ATE 0.77 -> 0.99 cm on the 3-minute loop).
// 2026-12-25 (session 19), another VM, whose memory answers a dependent load
// over 128-256 MB in 205-221 ns (13-17 ns within its L3): session 18's HEAD
// gives median 11.4-13.4 ms, 6.4-7.6x, ATE 0.440422 cm (identical). A
// bucket's count and deleted bits moved onto its first cache line (they were
// a demand miss per bucket scanned): 3 A/B pairs 6.84/6.49/6.48 ->
// 7.32/6.59/6.57x, same answers. 12 or 16 interleaved walks instead of 8:
// slower (6.63/6.93x and 6.42/6.28x against 6.77/7.25x). The registration's
// searches in Z-order of 0.25 m cells instead of the scan's voxel order
// (bit-identical results): no change (3 pairs, means 7.98 -> 7.95x).
// FORESTINV_BENCH_SURVEY=DIR runs on an existing survey; FORESTINV_BENCH_PROFILE=1
// prints the error every 10 s and how much of it is a time lag;
// FORESTINV_BENCH_POINTS_PER_SECOND=N simulates the MID360 firing N points/s
// (the datasheet's 200 000 returns ~7.3k points per scan in this forest, the
// rest is sky; 550 000 returns ~20.6k, the 20k-point scan).
// FORESTINV_BENCH_MAX_REGISTRATION_POINTS=N sets odometry.max_registration_points.
// FORESTINV_BENCH_WIND_SWAY_M=A simulates foliage swaying A metres (scene.wind_sway_m);
// FORESTINV_BENCH_SCAN_LABELS=1 gives the odometry the survey's truth labels
// (odometry.scan_labels = truth_labels.bag): foliage is then not registered.
// peak_rss_mb is the process's peak so far (the 2-thread run follows the 1-thread one).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sys/resource.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/io/survey_reader.hpp"
#include "forestinv/io/tum.hpp"
#include "forestinv/odometry/lidar_inertial_odometry.hpp"
#include "forestinv/pipeline/labelled_scans.hpp"
#include "forestinv/pipeline/simulate.hpp"

namespace {

namespace fs = std::filesystem;
using namespace forestinv;

// FORESTINV_BENCH_SURVEY=DIR uses an existing simulated survey (DIR/survey.bag, DIR/trajectory.tum).
bool OwnSurvey() { return std::getenv("FORESTINV_BENCH_SURVEY") == nullptr; }

const std::string& Survey() {
  static const std::string dir = [] {
    if (!OwnSurvey()) return std::string(std::getenv("FORESTINV_BENCH_SURVEY"));
    const std::string out = (fs::temp_directory_path() / ("odometry_lio_bench_" + std::to_string(getpid()))).string();
    const char* duration = std::getenv("FORESTINV_BENCH_DURATION_S");
    const std::string seconds = duration != nullptr ? duration : "30";
    std::vector<std::string> sets = {"run.seed=3", "platform.duration_s=" + seconds};
    if (const char* rate = std::getenv("FORESTINV_BENCH_POINTS_PER_SECOND")) {
      sets.push_back(std::string("sensor.points_per_second=") + rate);
    }
    if (const char* sway = std::getenv("FORESTINV_BENCH_WIND_SWAY_M")) {
      sets.push_back(std::string("scene.wind_sway_m=") + sway);
    }
    pipeline::Simulate(config::ResolveSections<config::SimConfig>(pipeline::FindSimPreset("paper-birch-25m"), sets),
                       out, true);
    return out;
  }();
  return dir;
}

// Truth at a stamp: the nearest truth pose (200 Hz truth, so within 2.5 ms).
Eigen::Vector3d TruthPosition(const std::vector<io::StampedPose>& truth, int64_t stamp_ns) {
  auto it = std::lower_bound(truth.begin(), truth.end(), stamp_ns,
                             [](const io::StampedPose& p, int64_t t) { return p.stamp_ns < t; });
  if (it == truth.end()) return truth.back().world_from_body.translation();
  if (it != truth.begin() && stamp_ns - std::prev(it)->stamp_ns < it->stamp_ns - stamp_ns) --it;
  return it->world_from_body.translation();
}

// ATE RMSE and max after the rigid (Umeyama) alignment; with `profile`, the
// error every 10 s to stderr.
std::pair<double, double> Ate(const std::vector<io::StampedPose>& estimate, const std::vector<io::StampedPose>& truth,
                              bool profile = false) {
  std::vector<Eigen::Vector3d> a, b;
  Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mb = Eigen::Vector3d::Zero();
  for (const auto& p : estimate) {
    a.push_back(p.world_from_body.translation());
    b.push_back(TruthPosition(truth, p.stamp_ns));
    ma += a.back();
    mb += b.back();
  }
  ma /= double(a.size());
  mb /= double(b.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) cov += (b[i] - mb) * (a[i] - ma).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) s(2, 2) = -1;
  const Eigen::Matrix3d r = svd.matrixU() * s * svd.matrixV().transpose();
  double ss = 0, worst = 0;
  if (profile) {
    // How much of the error is a time lag: error ≈ δ · v (truth velocity).
    double num = 0, den = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      const Eigen::Vector3d v = (TruthPosition(truth, estimate[i].stamp_ns + 5000000) -
                                 TruthPosition(truth, estimate[i].stamp_ns - 5000000)) / 0.01;
      num += v.dot(r * (a[i] - ma) + mb - b[i]);
      den += v.squaredNorm();
    }
    std::fprintf(stderr, "  error along the velocity: a lag of %.1f ms\n", 1e3 * num / den);
  }
  for (size_t i = 0; i < a.size(); ++i) {
    const double e = (r * (a[i] - ma) + mb - b[i]).norm();
    ss += e * e;
    worst = std::max(worst, e);
    if (profile && i % 100 == 0) {
      const Eigen::Vector3d d = r * (a[i] - ma) + mb - b[i];
      std::fprintf(stderr, "  t %6.1f s  error %6.2f %6.2f %6.2f cm\n",
                   (estimate[i].stamp_ns - estimate[0].stamp_ns) * 1e-9, d.x() * 100, d.y() * 100, d.z() * 100);
    }
  }
  return {std::sqrt(ss / double(a.size())), worst};
}

void BM_OdometryPaperBirch(benchmark::State& state) {
  const std::string survey = Survey();
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  config::InputOptions input;
  input.imu_from_lidar_xyz_qxyzw = {0, 0, 0.1, 0, 0, 0, 1};  // the simulator's default
  Eigen::Isometry3d imu_from_lidar = Eigen::Isometry3d::Identity();
  imu_from_lidar.translation() = Eigen::Vector3d(0, 0, 0.1);
  odometry::OdometryResult result;
  double wall_s = 0;
  for (auto _ : state) {
    auto reader = io::OpenSurvey(survey + "/survey.bag", input);
    const auto t0 = std::chrono::steady_clock::now();
    config::OdometryOptions options;
    if (const char* cap = std::getenv("FORESTINV_BENCH_MAX_REGISTRATION_POINTS")) {
      options.max_registration_points = std::atoi(cap);
    }
    std::unique_ptr<io::SurveyReader> labels;
    odometry::ScanLabeller labeller;
    if (std::getenv("FORESTINV_BENCH_SCAN_LABELS") != nullptr) {
      options.scan_labels = survey + "/truth_labels.bag";
      labels = io::OpenSurvey(options.scan_labels, pipeline::ScanLabelLogInput(input));
      labeller = odometry::LabelsFromLog(*labels);
    }
    // As the stage does: the keyframe clouds spilled to a file (unnamed, in the system's temporary folder).
    result = odometry::RunOdometry(*reader, options, imu_from_lidar, {}, labeller,
                                   std::filesystem::temp_directory_path().string());
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  std::vector<double> ms;
  double points = 0;
  for (const auto& d : result.diagnostics) {
    ms.push_back(d.time_ms);
    points += static_cast<double>(d.raw_points);
  }
  std::sort(ms.begin(), ms.end());
  const auto truth = io::ReadTum(survey + "/trajectory.tum");
  const bool profile = std::getenv("FORESTINV_BENCH_PROFILE") != nullptr;
  const auto [front_rmse, front_worst] = Ate(result.front_end_trajectory, truth, profile);
  const auto [rmse, worst] = Ate(result.trajectory, truth, profile);
  const double log_s = (result.trajectory.back().stamp_ns - result.trajectory.front().stamp_ns) * 1e-9;
  state.counters["scans"] = static_cast<double>(ms.size());
  state.counters["points_per_scan"] = points / static_cast<double>(ms.size());
  state.counters["ms_per_scan_median"] = ms[ms.size() / 2];
  state.counters["ms_per_scan_p95"] = ms[ms.size() * 95 / 100];
  state.counters["ms_per_scan_max"] = ms.back();
  state.counters["real_time_factor"] = log_s / wall_s;
  state.counters["ate_rmse_cm"] = rmse * 100;
  state.counters["ate_max_cm"] = worst * 100;
  state.counters["front_end_ate_rmse_cm"] = front_rmse * 100;
  state.counters["front_end_ate_max_cm"] = front_worst * 100;
  state.counters["loops_closed"] = static_cast<double>(result.loops_closed);
  state.counters["loop_candidates"] = static_cast<double>(result.loops.size());
  state.counters["distance_m"] = result.distance_m;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_mb"] = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB
}

BENCHMARK(BM_OdometryPaperBirch)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  if (OwnSurvey()) fs::remove_all(Survey(), ec);
  return 0;
}
