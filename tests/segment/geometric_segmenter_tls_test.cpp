// The geometric segmenter on a real TLS plot without truth labels: TreeLS's
// 10 × 10 m pine plot with terrain (../shared/data/forest/treels_pine_plot.las,
// GPL-3, see DESCRIPTION.TreeLS). What is checked is what any correct
// segmentation of it must show: a ground share that a terrestrial scan of an
// open pine stand has, a ground surface close to the lowest returns, and trunk
// points that form vertical columns — stems — in a number a 10 × 10 m plot holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "forestinv/core/semantic_class.hpp"
#include "forestinv/io/cloud_file.hpp"
#include "forestinv/segment/geometric_segmenter.hpp"
#include "support/test_support.hpp"

namespace forestinv::segment {
namespace {

TEST(GeometricSegmenterTlsTest, PinePlotHasGroundAndVerticalStems) {
  std::string path;
  FORESTINV_REQUIRE_SHARED("forest/treels_pine_plot.las", path);
  const PointCloud map = io::ReadPointCloud(path);
  SegmentStats stats;
  std::vector<float> h;
  const auto labels = SegmentGeometric(map, config::SegmentOptions(), &stats, &h);
  const double n = static_cast<double>(map.size());
  const double ground = stats.class_points[1] / n, trunk = stats.class_points[2] / n;
  const double foliage = stats.class_points[3] / n, other = stats.class_points[4] / n;
  std::printf("%zu points in %.3f s: ground %.3f, trunk %.3f, foliage %.3f, other %.3f; trunk pieces %zu kept %zu\n",
              map.size(), stats.elapsed_s, ground, trunk, foliage, other, stats.trunk_pieces, stats.trunk_pieces_kept);
  EXPECT_GT(ground, 0.08);
  EXPECT_LT(ground, 0.35);
  EXPECT_GT(trunk, 0.08);  // stems seen all round by several scans
  EXPECT_LT(other, 0.02);

  // The plot's terrain: heights of ground points stay within the ground band,
  // and no cluster of points sits far below the surface.
  int64_t below = 0;
  for (size_t i = 0; i < map.size(); ++i) below += h[i] < -0.3 ? 1 : 0;
  EXPECT_LT(below, static_cast<int64_t>(0.002 * n));

  // Stems: trunk points between 0.5 and 3 m above ground in 0.25 m columns;
  // adjacent occupied columns (8-connected) are one stem. Each stem must be a
  // vertical column: it covers most of that height range, and its trunk points
  // there are within a stem's width of its centre.
  constexpr double kCellM = 0.25;
  std::map<std::pair<int, int>, std::vector<size_t>> columns;
  for (size_t i = 0; i < map.size(); ++i) {
    if (labels[i] != static_cast<uint8_t>(SemanticClass::kTrunk) || h[i] < 0.5 || h[i] > 3.0) continue;
    columns[{static_cast<int>(std::floor(map.xyz[i].x() / kCellM)), static_cast<int>(std::floor(map.xyz[i].y() / kCellM))}]
        .push_back(i);
  }
  std::map<std::pair<int, int>, int> stem_of;
  std::vector<std::vector<size_t>> stems;
  for (const auto& [cell, points] : columns) {
    if (stem_of.count(cell)) continue;
    const int id = static_cast<int>(stems.size());
    stems.emplace_back();
    std::vector<std::pair<int, int>> todo = {cell};
    stem_of[cell] = id;
    while (!todo.empty()) {
      const auto c = todo.back();
      todo.pop_back();
      const auto& pts = columns.at(c);
      stems[id].insert(stems[id].end(), pts.begin(), pts.end());
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          const std::pair<int, int> d{c.first + dx, c.second + dy};
          if (columns.count(d) && !stem_of.count(d)) {
            stem_of[d] = id;
            todo.push_back(d);
          }
        }
      }
    }
  }
  int vertical = 0;
  for (const auto& s : stems) {
    if (s.size() < 100) continue;  // a speck
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i : s) {
      centre += map.xyz[i].head<2>();
      lo = std::min<double>(lo, h[i]);
      hi = std::max<double>(hi, h[i]);
    }
    centre /= static_cast<double>(s.size());
    double spread = 0;
    for (size_t i : s) spread = std::max(spread, (map.xyz[i].head<2>() - centre).norm());
    std::printf("stem at (%.2f, %.2f): %zu points, heights %.2f-%.2f m, radius of spread %.2f m\n", centre.x(),
                centre.y(), s.size(), lo, hi, spread);
    // 0.6 m: a stem with the branch stubs beside it (up to 0.51 m seen), not a crown.
    EXPECT_LT(spread, 0.6) << "not a vertical column";
    if (hi - lo > 2.0) ++vertical;
  }
  std::printf("%d stems spanning 0.5-3 m\n", vertical);
  EXPECT_GE(vertical, 8);
  EXPECT_LE(vertical, 20);
}

}  // namespace
}  // namespace forestinv::segment
