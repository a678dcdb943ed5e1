// The stem map places trees through the DEM's georeference: a tree at a known
// map position is drawn at the pixel the frame gives, over the hillshade.
#include "forestinv/report/stem_map.hpp"

#include <gtest/gtest.h>

#include "forestinv/core/error.hpp"
#include "forestinv/report/canvas.hpp"
#include "forestinv/report/chart_style.hpp"

namespace forestinv::report {
namespace {

using V = Eigen::Vector2d;

TreeRow Tree(int id, double x, double y, double dbh_cm, const std::string& quality = "ok") {
  TreeRow r;
  r.tree_id = id;
  r.x_m = x;
  r.y_m = y;
  r.dbh_cm = dbh_cm;
  r.quality = quality;
  return r;
}

// 200 × 100 cells of 0.5 m with the north-west corner at (100, 500): x ∈ [100,
// 200], y ∈ [450, 500]. The hillshade is 180 everywhere but the western 20
// columns (x < 110), which are nodata.
struct Dem {
  Raster raster{200, 100, 100, 500, 0.5, 1.0f};
  dem::HillshadeImage shade;
  Dem() {
    shade.width = 200;
    shade.height = 100;
    shade.values.assign(200 * 100, 180);
    for (int r = 0; r < 100; ++r) {
      for (int c = 0; c < 20; ++c) shade.values[static_cast<size_t>(r) * 200 + c] = 0;
    }
  }
};

TEST(StemMapTest, FrameFromTheDemExtent) {
  const Dem d;
  // 100 × 50 m plus a 4 m margin (4 % of 100 m): 108 × 58 m, 1000 px wide.
  const MapFrame f = StemMapFrame({}, d.raster, {}, 1000);
  EXPECT_DOUBLE_EQ(f.x_min_m, 96.0);
  EXPECT_DOUBLE_EQ(f.y_max_m, 504.0);
  EXPECT_DOUBLE_EQ(f.px_per_m, 1000 / 108.0);
  EXPECT_EQ(f.width_px, 1000);
  EXPECT_EQ(f.height_px, 537);  // 58 · 9.259 = 537.04
  EXPECT_DOUBLE_EQ(f.PixelX(150), 54 * 1000 / 108.0);
  EXPECT_DOUBLE_EQ(f.PixelY(475), 29 * 1000 / 108.0);
  // A tree outside the DEM widens the extent.
  const MapFrame wide = StemMapFrame({Tree(1, 250, 475, 30)}, d.raster, {}, 1000);
  EXPECT_LT(wide.x_min_m, 96.0);
  EXPECT_GT(wide.x_min_m + wide.width_px / wide.px_per_m, 250.0);
  // Nothing at all: 20 × 20 m around the origin plus the 1 m minimum margin.
  const MapFrame none = StemMapFrame({}, Raster(), {}, 500);
  EXPECT_DOUBLE_EQ(none.x_min_m, -11.0);
  EXPECT_EQ(none.width_px, 500);
  EXPECT_EQ(none.height_px, 500);
}

TEST(StemMapTest, RadiusGrowsWithDbh) {
  EXPECT_DOUBLE_EQ(StemMapRadiusPx(40, 1000), 10.0);
  EXPECT_DOUBLE_EQ(StemMapRadiusPx(80, 1000), 20.0);
  EXPECT_DOUBLE_EQ(StemMapRadiusPx(1, 1000), 2.5);
}

TEST(StemMapTest, TreesAndHillshadeWhereTheGeoreferenceSays) {
  const Dem d;
  const std::vector<TreeRow> rows{Tree(1, 150, 475, 40), Tree(2, 130, 460, 30, "partial_arc"),
                                  Tree(3, 170, 490, NAN, "few_points")};
  const std::vector<uint8_t> png = StemMapPng(rows, d.raster, d.shade, {}, 1000);
  const RgbImage im = DecodePng(png);
  const MapFrame f = StemMapFrame(rows, d.raster, {}, 1000);
  ASSERT_EQ(im.width, 1000);
  ASSERT_EQ(im.height, f.height_px + 44);  // the legend strip
  auto px = [&](double x, double y) {
    return im.At(static_cast<int>(f.PixelX(x)), static_cast<int>(f.PixelY(y)));
  };
  EXPECT_EQ(px(150, 475), chart_style::kOk);
  // 40 cm: radius 10 px; 7 px east still green, 13 px east not.
  EXPECT_EQ(im.At(static_cast<int>(f.PixelX(150)) + 7, static_cast<int>(f.PixelY(475))), chart_style::kOk);
  EXPECT_EQ(im.At(static_cast<int>(f.PixelX(150)) + 13, static_cast<int>(f.PixelY(475))),
            (Rgb{180, 180, 180}));
  EXPECT_EQ(px(130, 460), chart_style::kFlagged);
  // The failed tree is a red cross: red at its centre.
  const Rgb failed = px(170, 490);
  EXPECT_GT(failed.r, 150);
  EXPECT_LT(failed.g, 100);
  // Hillshade inside the DEM, nodata grey in its western strip and outside it.
  EXPECT_EQ(px(140, 480), (Rgb{180, 180, 180}));
  EXPECT_EQ(px(105, 470), chart_style::kNodata);
  EXPECT_EQ(px(98, 470), chart_style::kNodata);
  EXPECT_EQ(StemMapPng(rows, d.raster, d.shade, {}, 1000), png);  // deterministic
}

// Dark pixels in a box right of a tree's circle, where its label goes.
int LabelInk(const RgbImage& im, const MapFrame& f, const TreeRow& t) {
  const int x0 = static_cast<int>(f.PixelX(t.x_m) + StemMapRadiusPx(t.dbh_cm, 1000) + 2);
  const int y0 = static_cast<int>(f.PixelY(t.y_m));
  int ink = 0;
  for (int y = y0 - 6; y <= y0 + 6; ++y) {
    for (int x = x0; x < x0 + 20; ++x) ink += im.At(x, y).r < 100;
  }
  return ink;
}

TEST(StemMapTest, FlaggedTreesCarryTheirId) {
  const Dem d;
  const std::vector<TreeRow> rows{Tree(1, 130, 475, 20), Tree(42, 170, 475, 20, "poor_fit")};
  const RgbImage im = DecodePng(StemMapPng(rows, d.raster, d.shade, {}, 1000));
  const MapFrame f = StemMapFrame(rows, d.raster, {}, 1000);
  EXPECT_EQ(LabelInk(im, f, rows[0]), 0);
  EXPECT_GT(LabelInk(im, f, rows[1]), 10);
}

TEST(StemMapTest, PlotOutlineIsDrawn) {
  const Dem d;
  const std::vector<V> polygon{V(120, 455), V(180, 455), V(180, 495), V(120, 495)};
  const RgbImage im = DecodePng(StemMapPng({}, d.raster, d.shade, polygon, 1000));
  const MapFrame f = StemMapFrame({}, d.raster, polygon, 1000);
  // The middle of the southern edge, thickness 2: blue there or on the next row.
  const int x = static_cast<int>(f.PixelX(150)), y = static_cast<int>(f.PixelY(455));
  int blue_rows = 0;
  for (int dy = -2; dy <= 2; ++dy) {
    const Rgb p = im.At(x, y + dy);
    blue_rows += p.b > 150 && p.r < 120;
  }
  EXPECT_GE(blue_rows, 1);
  EXPECT_EQ(im.At(x, y - 10), (Rgb{180, 180, 180}));  // inside the plot: hillshade
}

TEST(StemMapTest, NoDemNoTreesStillAnImage) {
  const RgbImage im = DecodePng(StemMapPng({}, Raster(), dem::HillshadeImage{}, {}, 400));
  EXPECT_EQ(im.width, 720);  // the legend's minimum width
  EXPECT_EQ(im.height, 400 + 44);
}

TEST(StemMapTest, MismatchedHillshadeThrows) {
  const Dem d;
  dem::HillshadeImage small;
  small.width = 10;
  small.height = 10;
  small.values.assign(100, 1);
  EXPECT_THROW(StemMapPng({}, d.raster, small, {}, 1000), Error);
  EXPECT_THROW(StemMapPng({}, d.raster, d.shade, {}, 50), Error);
}

}  // namespace
}  // namespace forestinv::report
