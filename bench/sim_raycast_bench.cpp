// Ray-casting throughput on a forest-like scene built here: an undulating
// terrain grid (~100 k triangles), 40 tapered stem meshes (~10 k triangles
// each) and 200 k foliage spheres in their crowns (~700 k primitives). Reports
// the BVH build time, nearest-hit rays/s on 1 and 2 threads for MID360-like
// beams cast from ground-level sensor positions among the trees, and full
// survey beams/s (footprint sub-rays, noise, mixed echoes) through TraceBeam.
// *_per_s counters use wall time; *_per_core_s use process CPU time, which a
// machine shared with other jobs distorts less.
#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Geometry>
#include <cmath>
#include <ctime>
#include <random>

#include "forestinv/sim/beam_return.hpp"
#include "forestinv/sim/lidar_mid360.hpp"
#include "forestinv/sim/ray_caster.hpp"

namespace {

using forestinv::SemanticClass;
using forestinv::sim::Beam;
using forestinv::sim::BeamDirection;
using forestinv::sim::RayCaster;
using forestinv::sim::SceneGeometry;
using forestinv::sim::SurfaceTag;

constexpr double kPi = 3.14159265358979323846;
constexpr float kHalfPlotM = 30.0f;
constexpr int kTerrainCells = 224;  // 224² × 2 ≈ 100 k triangles
constexpr int kNumTrees = 40;
constexpr int kStemSegments = 48;
constexpr int kStemRows = 104;  // 48 × 104 × 2 ≈ 10 k triangles
constexpr int kSpheresPerTree = 5000;

float GroundZ(float x, float y) {
  return 0.4f * std::sin(0.21f * x) * std::cos(0.17f * y) + 0.05f * std::sin(1.3f * x + 0.7f * y);
}

void AddTerrain(SceneGeometry* g) {
  const uint32_t tag = g->AddTag(SurfaceTag{SemanticClass::kGround, -1, 0.25f});
  const int first = static_cast<int>(g->vertices.size());
  const float step = 2 * kHalfPlotM / kTerrainCells;
  for (int j = 0; j <= kTerrainCells; ++j) {
    for (int i = 0; i <= kTerrainCells; ++i) {
      const float x = -kHalfPlotM + step * i, y = -kHalfPlotM + step * j;
      g->AddVertex({x, y, GroundZ(x, y)});
    }
  }
  const auto at = [&](int i, int j) { return first + j * (kTerrainCells + 1) + i; };
  for (int j = 0; j < kTerrainCells; ++j) {
    for (int i = 0; i < kTerrainCells; ++i) {
      g->AddIndexedTriangle(at(i, j), at(i + 1, j), at(i + 1, j + 1), tag);
      g->AddIndexedTriangle(at(i, j), at(i + 1, j + 1), at(i, j + 1), tag);
    }
  }
}

// A tapered stem from the ground to `height` with a crown of small spheres.
void AddTree(SceneGeometry* g, int32_t id, const Eigen::Vector2f& xy, float radius, float height,
             std::mt19937* rng) {
  const uint32_t stem = g->AddTag(SurfaceTag{SemanticClass::kTrunk, id, 0.45f});
  const uint32_t leaves = g->AddTag(SurfaceTag{SemanticClass::kFoliage, id, 0.35f});
  const float z0 = GroundZ(xy.x(), xy.y()) - 0.1f;
  const int first = static_cast<int>(g->vertices.size());
  for (int r = 0; r <= kStemRows; ++r) {
    const float f = static_cast<float>(r) / kStemRows;
    const float rr = radius * (1.0f - 0.8f * f);
    for (int s = 0; s < kStemSegments; ++s) {
      const double a = 2 * kPi * s / kStemSegments;
      g->AddVertex({xy.x() + rr * static_cast<float>(std::cos(a)),
                    xy.y() + rr * static_cast<float>(std::sin(a)), z0 + f * height});
    }
  }
  const auto at = [&](int s, int r) { return first + r * kStemSegments + (s % kStemSegments); };
  for (int r = 0; r < kStemRows; ++r) {
    for (int s = 0; s < kStemSegments; ++s) {
      g->AddIndexedTriangle(at(s, r), at(s + 1, r), at(s + 1, r + 1), stem);
      g->AddIndexedTriangle(at(s, r), at(s + 1, r + 1), at(s, r + 1), stem);
    }
  }
  std::uniform_real_distribution<float> u(-1, 1), size(0.04f, 0.15f);
  for (int i = 0; i < kSpheresPerTree; ++i) {
    Eigen::Vector3f p;
    do {
      p = Eigen::Vector3f(u(*rng), u(*rng), u(*rng));
    } while (p.squaredNorm() > 1);
    g->AddSphere(
        {xy.x() + 3.0f * p.x(), xy.y() + 3.0f * p.y(), z0 + height * (0.7f + 0.25f * p.z())},
        size(*rng), leaves);
  }
}

// Process CPU time (all threads), so a rate per core can be reported that a
// busy machine does not distort the way wall time is.
double ProcessCpuS() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct Bench {
  SceneGeometry scene;
  std::vector<Eigen::Vector2f> trees;
  std::vector<Eigen::Vector3f> origins;  // sensor positions between the trees
  std::vector<Eigen::Vector3f> directions;
};

const Bench& Scene() {
  static const Bench bench = [] {
    Bench b;
    std::mt19937 rng(11);
    AddTerrain(&b.scene);
    std::uniform_real_distribution<float> pos(-0.8f * kHalfPlotM, 0.8f * kHalfPlotM);
    std::uniform_real_distribution<float> radius(0.1f, 0.25f), height(15, 22);
    while (static_cast<int>(b.trees.size()) < kNumTrees) {
      const Eigen::Vector2f xy(pos(rng), pos(rng));
      bool clear = true;
      for (const auto& t : b.trees) clear = clear && (t - xy).norm() > 4;
      if (!clear) continue;
      b.trees.push_back(xy);
      AddTree(&b.scene, static_cast<int32_t>(b.trees.size()), xy, radius(rng), height(rng), &rng);
    }
    while (b.origins.size() < 16) {
      const Eigen::Vector2f xy(pos(rng), pos(rng));
      bool clear = true;
      for (const auto& t : b.trees) clear = clear && (t - xy).norm() > 1.5f;
      if (clear) b.origins.emplace_back(xy.x(), xy.y(), GroundZ(xy.x(), xy.y()) + 1.0f);
    }
    // One second of MID360 beams (200 k directions).
    const forestinv::sim::Mid360Model model(10, 0);
    for (int64_t k = 0; k < 10; ++k) {
      for (const Beam& beam : model.FrameBeams(k)) b.directions.push_back(BeamDirection(beam));
    }
    return b;
  }();
  return bench;
}

void BM_BuildBvh(benchmark::State& state) {
  const Bench& b = Scene();
  for (auto _ : state) {
    const RayCaster caster(b.scene);
    benchmark::DoNotOptimize(caster.NumNodes());
  }
  const RayCaster caster(b.scene);
  state.counters["primitives"] = static_cast<double>(caster.NumPrimitives());
  state.counters["nodes"] = static_cast<double>(caster.NumNodes());
  state.counters["depth"] = caster.BvhDepth();
}
BENCHMARK(BM_BuildBvh)->Unit(benchmark::kMillisecond)->Iterations(3);

const RayCaster& Caster() {
  static const RayCaster caster(Scene().scene);
  return caster;
}

// Casts every direction from every 4th origin, over `threads` TBB threads.
void BM_CastRays(benchmark::State& state) {
  const Bench& b = Scene();
  const RayCaster& caster = Caster();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<size_t>(state.range(0)));
  const size_t n = b.directions.size();
  int64_t rays = 0, hits = 0;
  size_t origin = 0;
  const double cpu_start_s = ProcessCpuS();
  for (auto _ : state) {
    const Eigen::Vector3f o = b.origins[origin++ % b.origins.size()];
    hits += tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, 1024), int64_t{0},
        [&](const tbb::blocked_range<size_t>& r, int64_t count) {
          for (size_t i = r.begin(); i != r.end(); ++i) {
            count += caster.Cast(o, b.directions[i], 70.0f).hit ? 1 : 0;
          }
          return count;
        },
        [](int64_t a, int64_t c) { return a + c; });
    rays += static_cast<int64_t>(n);
  }
  const double cpu_s = ProcessCpuS() - cpu_start_s;
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_core_s"] = static_cast<double>(rays) / cpu_s;
  state.counters["hit_share"] = static_cast<double>(hits) / static_cast<double>(rays);
}
// 16 iterations: one per sensor position.
BENCHMARK(BM_CastRays)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Iterations(16)
    ->Unit(benchmark::kMillisecond);

// Whole beams as the survey traces them: centre + 4 footprint rays, noise.
void BM_TraceBeams(benchmark::State& state) {
  const Bench& b = Scene();
  const RayCaster& caster = Caster();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<size_t>(state.range(0)));
  const forestinv::sim::BeamPhysics physics;  // 2 mrad divergence
  const size_t n = b.directions.size();
  int64_t beams = 0;
  int64_t frame = 0;
  const double cpu_start_s = ProcessCpuS();
  for (auto _ : state) {
    const Eigen::Vector3f o = b.origins[frame % b.origins.size()];
    const int64_t points = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, 1024), int64_t{0},
        [&](const tbb::blocked_range<size_t>& r, int64_t count) {
          for (size_t i = r.begin(); i != r.end(); ++i) {
            const forestinv::sim::BeamRandom random(1, frame, static_cast<int64_t>(i));
            count += forestinv::sim::TraceBeam(caster, b.scene, o, b.directions[i], physics, random)
                             .valid
                         ? 1
                         : 0;
          }
          return count;
        },
        [](int64_t a, int64_t c) { return a + c; });
    benchmark::DoNotOptimize(points);
    beams += static_cast<int64_t>(n);
    ++frame;
  }
  state.counters["beams_per_s"] =
      benchmark::Counter(static_cast<double>(beams), benchmark::Counter::kIsRate);
  state.counters["beams_per_core_s"] = static_cast<double>(beams) / (ProcessCpuS() - cpu_start_s);
}
BENCHMARK(BM_TraceBeams)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Iterations(8)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
