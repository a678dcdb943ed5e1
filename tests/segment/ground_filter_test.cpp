#include "forestinv/segment/ground_filter.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>
#include <vector>

#include "forestinv/core/error.hpp"

namespace forestinv::segment {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A 20° slope descending towards +x, with a rock (a 1 × 1 m block 0.5 m high),
// a log (0.3 m thick, 4 m long) and a blind disc of 2.5 m radius around
// (−4, −4) where only a stem from 2 to 5 m above the ground is seen (the
// ground around a sensor's path).
struct Scene {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> kind;  // 0 ground, 1 rock top, 2 log, 3 stem
};
double Terrain(double x, double y) { return -std::tan(20 * kPi / 180) * x + 0.05 * std::sin(0.4 * y); }

Scene MakeScene(uint64_t seed) {
  Scene s;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-10, 10), unit(0, 1);
  std::normal_distribution<double> noise(0, 0.01);
  const Eigen::Vector2d blind(-4, -4);
  for (int i = 0; i < 12000; ++i) {
    const double x = u(rng), y = u(rng);
    if ((Eigen::Vector2d(x, y) - blind).norm() < 2.5) continue;
    const bool rock = std::abs(x - 3) < 0.5 && std::abs(y - 3) < 0.5;
    const bool log = std::abs(y + 2) < 0.15 && x > 0 && x < 4;
    if (rock || log) continue;  // hidden under them
    s.points.emplace_back(x, y, Terrain(x, y) + noise(rng));
    s.kind.push_back(0);
  }
  for (int i = 0; i < 800; ++i) {  // rock top
    const double x = 2.5 + unit(rng), y = 2.5 + unit(rng);
    s.points.emplace_back(x, y, Terrain(x, y) + 0.5 + noise(rng));
    s.kind.push_back(1);
  }
  for (int i = 0; i < 1200; ++i) {  // log: upper half of a 0.15 m radius tube on the ground
    const double x = 4 * unit(rng), a = kPi * unit(rng);
    const double y = -2 + 0.15 * std::cos(a);
    s.points.emplace_back(x, y, Terrain(x, -2) + 0.15 + 0.15 * std::sin(a));
    s.kind.push_back(2);
  }
  for (int i = 0; i < 1500; ++i) {  // stem in the blind disc, seen from 2 m up
    const double a = kPi * unit(rng), z = 2 + 3 * unit(rng);
    const double x = blind.x() + 0.2 * std::cos(a), y = blind.y() + 0.2 * std::sin(a);
    s.points.emplace_back(x, y, Terrain(blind.x(), blind.y()) + z);
    s.kind.push_back(3);
  }
  return s;
}

TEST(GroundFilterTest, FollowsASlopeUnderRocksLogsAndABlindPatch) {
  const Scene s = MakeScene(1);
  const config::SegmentOptions o;
  const GroundFilterResult r = FilterGround(s.points, o);
  ASSERT_EQ(r.height_above_ground_m.size(), s.points.size());
  double sum_sq = 0;
  int n = 0;
  for (size_t i = 0; i < s.points.size(); ++i) {
    const double true_h = s.points[i].z() - Terrain(s.points[i].x(), s.points[i].y());
    const double h = r.height_above_ground_m[i];
    ASSERT_TRUE(std::isfinite(h)) << i;
    switch (s.kind[i]) {
      case 0:
        sum_sq += (h - true_h) * (h - true_h);
        ++n;
        break;
      case 1:
        EXPECT_NEAR(h, 0.5, 0.1) << "rock top";
        break;
      case 2:
        EXPECT_NEAR(h, true_h, 0.1) << "log";
        break;
      case 3:
        EXPECT_NEAR(h, true_h, 0.15) << "stem over the blind patch";
        break;
    }
  }
  const double rms = std::sqrt(sum_sq / n);
  EXPECT_LT(rms, 0.02);
  EXPECT_GT(r.ground_cells, r.seed_cells * 8 / 10);
  EXPECT_LT(r.ground_cells, r.seed_cells);
  // The surface itself, between the points, on the slope.
  EXPECT_NEAR(r.surface.HeightAt(-7.3, 6.1), Terrain(-7.3, 6.1), 0.03);
  EXPECT_TRUE(std::isnan(r.surface.HeightAt(50, 50)));
}

TEST(GroundFilterTest, SameForOneAndTwoThreads) {
  const Scene s = MakeScene(2);
  std::vector<float> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = FilterGround(s.points, config::SegmentOptions()).height_above_ground_m;
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = FilterGround(s.points, config::SegmentOptions()).height_above_ground_m;
  }
  EXPECT_EQ(one, two);
}

TEST(GroundFilterTest, EmptyAndTooWide) {
  EXPECT_TRUE(FilterGround({}, config::SegmentOptions()).height_above_ground_m.empty());
  EXPECT_THROW(FilterGround({Eigen::Vector3d::Zero(), Eigen::Vector3d(1e5, 1e5, 0)}, config::SegmentOptions()),
               Error);
}

}  // namespace
}  // namespace forestinv::segment
