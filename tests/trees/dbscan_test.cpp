#include "forestinv/trees/dbscan.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <deque>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "forestinv/core/error.hpp"

namespace forestinv::trees {
namespace {

// Blobs of varying density plus uniform noise: every kind of point (core,
// border, noise) and clusters that nearly touch.
std::vector<Eigen::Vector3d> BlobsAndNoise(int blobs, int per_blob, int noise, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 3.0);
  std::vector<Eigen::Vector3d> out;
  for (int b = 0; b < blobs; ++b) {
    const Eigen::Vector3d c(u(rng), u(rng), u(rng) / 3);
    std::normal_distribution<double> spread(0.0, 0.05 + 0.05 * (b % 3));
    for (int i = 0; i < per_blob; ++i) out.push_back(c + Eigen::Vector3d(spread(rng), spread(rng), spread(rng)));
  }
  for (int i = 0; i < noise; ++i) out.emplace_back(u(rng), u(rng), u(rng) / 3);
  std::shuffle(out.begin(), out.end(), rng);
  return out;
}

// Textbook DBSCAN on all-pairs distances: core points by the definition, clusters
// by breadth-first expansion over core points, numbered by smallest core index;
// border points by this library's documented rule (nearest core, ties → smaller
// index), noise otherwise.
DbscanResult Reference(const std::vector<Eigen::Vector3d>& p, double eps, int min_points) {
  const size_t n = p.size();
  std::vector<std::vector<uint32_t>> nbr(n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      if ((p[i] - p[j]).norm() <= eps) nbr[i].push_back(static_cast<uint32_t>(j));
    }
  }
  DbscanResult r;
  r.labels.assign(n, DbscanResult::kNoise);
  r.core.assign(n, 0);
  for (size_t i = 0; i < n; ++i) r.core[i] = nbr[i].size() >= static_cast<size_t>(min_points);
  for (size_t i = 0; i < n; ++i) {
    if (!r.core[i] || r.labels[i] != DbscanResult::kNoise) continue;
    const int32_t id = r.num_clusters++;
    std::deque<uint32_t> queue{static_cast<uint32_t>(i)};
    r.labels[i] = id;
    while (!queue.empty()) {
      const uint32_t q = queue.front();
      queue.pop_front();
      for (uint32_t j : nbr[q]) {
        if (r.core[j] && r.labels[j] == DbscanResult::kNoise) {
          r.labels[j] = id;
          queue.push_back(j);
        }
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (r.core[i]) continue;
    double best = std::numeric_limits<double>::infinity();
    for (uint32_t j : nbr[i]) {  // ascending j: a tie keeps the smaller index
      const double d = (p[i] - p[j]).squaredNorm();
      if (r.core[j] && d < best) {
        best = d;
        r.labels[i] = r.labels[j];
      }
    }
  }
  return r;
}

TEST(DbscanTest, EqualsReferenceOnRandomSets) {
  int sets_with_border = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    const auto points = BlobsAndNoise(6, 150, 300, seed);
    const double eps = 0.06 + 0.01 * static_cast<double>(seed % 4);
    const int min_points = 3 + static_cast<int>(seed % 5);
    const DbscanResult got = Dbscan(points, eps, min_points);
    const DbscanResult want = Reference(points, eps, min_points);
    ASSERT_EQ(got.core, want.core) << "seed " << seed;
    ASSERT_EQ(got.num_clusters, want.num_clusters) << "seed " << seed;
    // Same numbering rule on both sides, so the same partition means equal labels.
    ASSERT_EQ(got.labels, want.labels) << "seed " << seed;
    EXPECT_EQ(got.num_core + got.num_border + got.num_noise, points.size());
    EXPECT_GT(got.num_clusters, 1);
    EXPECT_GT(got.num_noise, 0u);
    sets_with_border += got.num_border > 0;
  }
  EXPECT_GT(sets_with_border, 6);
}

// Whatever the numbering, each border point lies within eps of a core point of its
// cluster (the DBSCAN definition), and a noise point of none.
TEST(DbscanTest, BorderAndNoisePointsSatisfyTheDefinition) {
  const auto points = BlobsAndNoise(8, 100, 400, 99);
  const double eps = 0.08;
  const DbscanResult got = Dbscan(points, eps, 5);
  for (size_t i = 0; i < points.size(); ++i) {
    if (got.core[i]) continue;
    std::set<int32_t> near;
    for (size_t j = 0; j < points.size(); ++j) {
      if (got.core[j] && (points[i] - points[j]).norm() <= eps) near.insert(got.labels[j]);
    }
    if (near.empty()) {
      EXPECT_EQ(got.labels[i], DbscanResult::kNoise);
    } else {
      EXPECT_EQ(near.count(got.labels[i]), 1u) << "point " << i;
    }
  }
}

TEST(DbscanTest, LabelsDoNotDependOnTheThreadCount) {
  const auto points = BlobsAndNoise(40, 2000, 20000, 5);
  DbscanResult one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = Dbscan(points, 0.05, 6);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = Dbscan(points, 0.05, 6);
  }
  EXPECT_EQ(one.labels, two.labels);
  EXPECT_EQ(one.core, two.core);
  EXPECT_GT(one.num_clusters, 10);
}

TEST(DbscanTest, HandChecked) {
  // Three points in a row 0.1 apart and one far away: with MinPts 3 the middle
  // one is the only core point, the ends are its border, the far one is noise.
  const std::vector<Eigen::Vector3d> p{{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}, {5, 5, 5}};
  const DbscanResult r = Dbscan(p, 0.1, 3);
  EXPECT_EQ(r.core, (std::vector<uint8_t>{0, 1, 0, 0}));
  EXPECT_EQ(r.labels, (std::vector<int32_t>{0, 0, 0, DbscanResult::kNoise}));
  EXPECT_EQ(r.num_clusters, 1);
  EXPECT_EQ(r.num_border, 2u);
  EXPECT_EQ(r.num_noise, 1u);
  // MinPts 1: every point is core, each isolated point its own cluster.
  EXPECT_EQ(Dbscan(p, 0.05, 1).num_clusters, 4);
  EXPECT_EQ(Dbscan(std::vector<Eigen::Vector3d>{}, 0.1, 3).num_clusters, 0);
}

TEST(DbscanTest, RejectsBadParameters) {
  const std::vector<Eigen::Vector3d> p{{0, 0, 0}};
  EXPECT_THROW(Dbscan(p, 0.0, 3), Error);
  EXPECT_THROW(Dbscan(p, 0.1, 0), Error);
  EXPECT_THROW(Dbscan({Eigen::Vector3d(NAN, 0, 0)}, 0.1, 3), Error);
}

}  // namespace
}  // namespace forestinv::trees
