// Tick values, and the histogram and scatter drawn where the data says.
#include "forestinv/report/charts.hpp"

#include <gtest/gtest.h>

#include "forestinv/report/canvas.hpp"
#include "forestinv/report/chart_style.hpp"

namespace forestinv::report {
namespace {

TreeRow Tree(int id, double dbh_cm, double height_m, const std::string& quality = "ok") {
  TreeRow r;
  r.tree_id = id;
  r.x_m = id;
  r.y_m = 0;
  r.dbh_cm = dbh_cm;
  r.height_m = height_m;
  r.quality = quality;
  return r;
}

TEST(ChartsTest, NiceTicks) {
  EXPECT_EQ(NiceTicks(0, 47, 6), (std::vector<double>{0, 10, 20, 30, 40, 50}));
  EXPECT_EQ(NiceTicks(0, 2, 3), (std::vector<double>{0, 1, 2}));
  const auto fine = NiceTicks(3.2, 3.9, 8);  // step 0.1
  ASSERT_EQ(fine.size(), 8u);
  EXPECT_NEAR(fine.front(), 3.2, 1e-12);
  EXPECT_NEAR(fine.back(), 3.9, 1e-12);
  EXPECT_EQ(NiceTicks(-7, 7, 5), (std::vector<double>{-10, -5, 0, 5, 10}));
  EXPECT_EQ(NiceTicks(5, 5, 5), NiceTicks(5, 6, 5));  // an empty range is [lo, lo + 1]
  EXPECT_EQ(NiceTicks(5, 6, 5), (std::vector<double>{5, 5.5, 6}));
}

TEST(ChartsTest, TickLabels) {
  EXPECT_EQ(TickLabel(20, 5), "20");
  EXPECT_EQ(TickLabel(12.5, 2.5), "12.5");
  EXPECT_EQ(TickLabel(0.30000000000000004, 0.1), "0.3");
  EXPECT_EQ(TickLabel(-0.0, 1), "0");
}

// Frame of a 640 × 400 chart (charts.cpp): x from 62 to 622, y from 354 (bottom) to 36.
double FrameX(double v, double lo, double hi) { return 62 + (v - lo) / (hi - lo) * 560; }
double FrameY(double v, double lo, double hi) { return 354 - (v - lo) / (hi - lo) * 318; }

TEST(ChartsTest, HistogramBarsHaveTheirCounts) {
  PlotStats s;
  s.n_trees = 3;
  s.dbh_class_width_cm = 5;
  s.dbh_classes = {{10, 15, 2, 20, 0.4}, {15, 20, 1, 10, 0.2}};
  const RgbImage im = DecodePng(DbhHistogramPng(s));
  ASSERT_EQ(im.width, 640);
  ASSERT_EQ(im.height, 400);
  // x axis 10 … 20 cm (the class limits), y axis 0 … 2 trees.
  const int left_bar_x = static_cast<int>(FrameX(12.5, 10, 20));
  const int right_bar_x = static_cast<int>(FrameX(17.5, 10, 20)) + 20;  // beside its count label
  EXPECT_EQ(im.At(left_bar_x, static_cast<int>(FrameY(1.5, 0, 2))), chart_style::kBar);   // 2 trees: up to 2
  EXPECT_EQ(im.At(right_bar_x, static_cast<int>(FrameY(0.5, 0, 2))), chart_style::kBar);  // 1 tree: up to 1
  EXPECT_EQ(im.At(right_bar_x, static_cast<int>(FrameY(1.5, 0, 2))), chart_style::kWhite);  // not higher
  EXPECT_EQ(DbhHistogramPng(s), DbhHistogramPng(s));
}

TEST(ChartsTest, HistogramWithoutTrees) {
  const RgbImage im = DecodePng(DbhHistogramPng(PlotStats{}, ChartSize{320, 200}));
  EXPECT_EQ(im.width, 320);
  EXPECT_EQ(im.height, 200);
}

// Nearest colour to `c` within `radius` pixels of (x, y), as a squared RGB distance.
int NearestColour(const RgbImage& im, int x, int y, int radius, Rgb c) {
  int best = 1 << 30;
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const Rgb p = im.At(x + dx, y + dy);
      const int d = (p.r - c.r) * (p.r - c.r) + (p.g - c.g) * (p.g - c.g) + (p.b - c.b) * (p.b - c.b);
      best = std::min(best, d);
    }
  }
  return best;
}

TEST(ChartsTest, ScatterPlacesTreesByDbhAndHeight) {
  // Axes 0 … 40 cm (ticks of 10) and 0 … 20 m (ticks of 5).
  const std::vector<TreeRow> rows{Tree(1, 25, 13), Tree(2, 40, 20), Tree(3, 32, 7, "partial_arc"),
                                  Tree(4, NAN, 9, "few_points"), Tree(5, 12, NAN)};
  const RgbImage im = DecodePng(HeightDbhScatterPng(rows));
  ASSERT_EQ(im.width, 640);
  const int x1 = static_cast<int>(std::lround(FrameX(25, 0, 40))),
            y1 = static_cast<int>(std::lround(FrameY(13, 0, 20)));
  EXPECT_EQ(im.At(x1, y1), chart_style::kOk);
  // The flagged tree is a hollow orange ring: orange near, not at, its centre.
  const int x3 = static_cast<int>(std::lround(FrameX(32, 0, 40))),
            y3 = static_cast<int>(std::lround(FrameY(7, 0, 20)));
  EXPECT_LT(NearestColour(im, x3, y3, 5, chart_style::kFlagged), 30 * 30);
  EXPECT_GT(NearestColour(im, x3, y3, 0, chart_style::kFlagged), 100 * 100);
  // Nothing green where no tree is: at 20 cm, 16 m.
  EXPECT_GT(NearestColour(im, static_cast<int>(FrameX(20, 0, 40)), static_cast<int>(FrameY(16, 0, 20)), 4,
                          chart_style::kOk),
            100 * 100);
  EXPECT_EQ(HeightDbhScatterPng(rows), HeightDbhScatterPng(rows));
  EXPECT_NO_THROW(DecodePng(HeightDbhScatterPng({})));
}

}  // namespace
}  // namespace forestinv::report
