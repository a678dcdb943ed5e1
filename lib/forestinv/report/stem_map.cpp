#include "forestinv/report/stem_map.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "forestinv/core/error.hpp"
#include "forestinv/report/canvas.hpp"
#include "forestinv/report/chart_style.hpp"

namespace forestinv::report {

namespace {

using namespace chart_style;

// Height of the strip under the map that holds the scale bar and legend (px).
constexpr int kStripPx = 44;
constexpr int kMinWidthPx = 720;

// The longest 1, 2 or 5 × 10^k metres not longer than `max_m`.
double ScaleBarM(double max_m) {
  const double magnitude = std::pow(10.0, std::floor(std::log10(max_m)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * magnitude <= max_m) return m * magnitude;
  }
  return magnitude;
}

// The scale bar at the left of the strip below the map (its top at strip_y).
void DrawScaleBar(Canvas& c, const MapFrame& f, double strip_y) {
  const double bar_m = ScaleBarM(0.25 * f.width_px / f.px_per_m);
  const double bar_px = bar_m * f.px_per_m;
  const double x0 = 16, y0 = strip_y + kStripPx - 12;
  // Two halves, solid and hollow, as on a printed map.
  c.Rect(x0, y0 - 5, x0 + bar_px / 2, y0, kInk, true);
  c.Rect(x0 + bar_px / 2, y0 - 5, x0 + bar_px, y0, kInk, false);
  c.Text("0", x0, y0 - 10, kLabelPx, kInk, Align::kCentre);
  c.Text(fmt::format("{:g} m", bar_m), x0 + bar_px, y0 - 10, kLabelPx, kInk, Align::kCentre);
}

void DrawNorthArrow(Canvas& c, const MapFrame& f) {
  const double x = f.width_px - 28.0, y = 22;
  c.Rect(x - 16, y - 12, x + 16, y + 44, kWhite, true);
  c.Polygon({x, y - 6, x + 9, y + 22, x, y + 16, x - 9, y + 22}, kInk, true);
  c.Text("N", x, y + 40, kTitlePx - 2, kInk, Align::kCentre);
}

void DrawCross(Canvas& c, double x, double y, double half_px, Rgb colour) {
  c.Line(x - half_px, y - half_px, x + half_px, y + half_px, colour, 2);
  c.Line(x - half_px, y + half_px, x + half_px, y - half_px, colour, 2);
}

// Markers and counts, and the 40 cm reference circle, right of the scale bar.
void DrawLegend(Canvas& c, const MapFrame& f, double strip_y, int n_ok, int n_flagged, int n_failed) {
  const double r40 = StemMapRadiusPx(40, std::max(f.width_px, f.height_px));
  const double y = strip_y + kStripPx / 2;
  double x = 0.25 * f.width_px + 48;
  c.Circle(x, y, 5, kOk, true);
  c.Text(fmt::format("ok ({})", n_ok), x + 10, y + kLabelPx / 2, kLabelPx, kInk);
  x += 100;
  c.Circle(x, y, 5, kFlagged, true);
  c.Text(fmt::format("flagged ({})", n_flagged), x + 10, y + kLabelPx / 2, kLabelPx, kInk);
  x += 120;
  DrawCross(c, x, y, 4, kFailed);
  c.Text(fmt::format("failed ({})", n_failed), x + 10, y + kLabelPx / 2, kLabelPx, kInk);
  x += 110 + r40;
  c.Circle(x, y, r40, kInk, false);
  c.Text("DBH 40 cm", x + r40 + 6, y + kLabelPx / 2, kLabelPx, kInk);
}

}  // namespace

double StemMapRadiusPx(double dbh_cm, int size_px) { return std::max(2.5, dbh_cm * size_px / 4000.0); }

MapFrame StemMapFrame(const std::vector<TreeRow>& rows, const Raster& dem,
                      const std::vector<Eigen::Vector2d>& polygon_m, int size_px) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  auto extend = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    lo = lo.cwiseMin(Eigen::Vector2d(x, y));
    hi = hi.cwiseMax(Eigen::Vector2d(x, y));
  };
  if (dem.width > 0 && dem.height > 0) {
    extend(dem.origin_x_m, dem.origin_y_m);
    extend(dem.origin_x_m + dem.width * dem.cell_size_m, dem.origin_y_m - dem.height * dem.cell_size_m);
  }
  for (const TreeRow& r : rows) extend(r.x_m, r.y_m);
  if (polygon_m.size() >= 3) {
    for (const Eigen::Vector2d& p : polygon_m) extend(p.x(), p.y());
  }
  if (!(lo.x() <= hi.x())) {
    lo = Eigen::Vector2d(-10, -10);
    hi = Eigen::Vector2d(10, 10);
  }
  const double margin_m = std::max(1.0, 0.04 * (hi - lo).maxCoeff());
  lo.array() -= margin_m;
  hi.array() += margin_m;
  MapFrame f;
  f.x_min_m = lo.x();
  f.y_max_m = hi.y();
  f.px_per_m = size_px / (hi - lo).maxCoeff();
  f.width_px = std::max(1, static_cast<int>(std::lround((hi.x() - lo.x()) * f.px_per_m)));
  f.height_px = std::max(1, static_cast<int>(std::lround((hi.y() - lo.y()) * f.px_per_m)));
  return f;
}

std::vector<uint8_t> StemMapPng(const std::vector<TreeRow>& rows, const Raster& dem,
                                const dem::HillshadeImage& hillshade,
                                const std::vector<Eigen::Vector2d>& polygon_m, int size_px) {
  const bool has_shade = hillshade.width > 0 && hillshade.height > 0;
  if (has_shade && (hillshade.width != dem.width || hillshade.height != dem.height)) {
    throw Error("stem map: hillshade of " + std::to_string(hillshade.width) + "x" +
                std::to_string(hillshade.height) + " cells for a DEM of " + std::to_string(dem.width) + "x" +
                std::to_string(dem.height));
  }
  if (size_px < 100) throw Error("stem map: size_px " + std::to_string(size_px) + " (at least 100)");
  const MapFrame f = StemMapFrame(rows, dem, polygon_m, size_px);
  // At least kMinWidthPx wide so the legend fits under a tall, narrow plot.
  Canvas c(std::max(f.width_px, kMinWidthPx), f.height_px + kStripPx, kNodata);
  c.Rect(0, f.height_px, c.Width(), f.height_px + kStripPx, kWhite, true);
  if (has_shade) {
    // The DEM's west/north edges and its far corner, in pixels.
    const int x0 = static_cast<int>(std::lround(f.PixelX(dem.origin_x_m)));
    const int y0 = static_cast<int>(std::lround(f.PixelY(dem.origin_y_m)));
    const int x1 = static_cast<int>(std::lround(f.PixelX(dem.origin_x_m + dem.width * dem.cell_size_m)));
    const int y1 = static_cast<int>(std::lround(f.PixelY(dem.origin_y_m - dem.height * dem.cell_size_m)));
    c.GreyImage(hillshade.values, hillshade.width, hillshade.height, x0, y0, x1 - x0, y1 - y0, kNodata);
  }
  if (polygon_m.size() >= 3) {
    std::vector<double> xy;
    for (const Eigen::Vector2d& p : polygon_m) {
      xy.push_back(f.PixelX(p.x()));
      xy.push_back(f.PixelY(p.y()));
    }
    c.Polygon(xy, kBoundary, false, 2);
  }
  // MapFrame counts from the top-left pixel's corner, the canvas from its centre.
  const std::vector<TreeRow> sorted = SortedByTreeId(rows);
  int n_ok = 0, n_flagged = 0, n_failed = 0;
  // Thick stems first, so thin ones next to them stay visible on top.
  std::vector<const TreeRow*> order;
  for (const TreeRow& r : sorted) order.push_back(&r);
  std::stable_sort(order.begin(), order.end(), [](const TreeRow* a, const TreeRow* b) {
    const double da = std::isfinite(a->dbh_cm) ? a->dbh_cm : 0, db = std::isfinite(b->dbh_cm) ? b->dbh_cm : 0;
    return da > db;
  });
  for (const TreeRow* r : order) {
    const TreeQuality q = ClassifyTree(*r);
    n_ok += q == TreeQuality::kOk;
    n_flagged += q == TreeQuality::kFlagged;
    n_failed += q == TreeQuality::kFailed;
    if (!std::isfinite(r->x_m) || !std::isfinite(r->y_m)) continue;
    const double x = f.PixelX(r->x_m) - 0.5, y = f.PixelY(r->y_m) - 0.5;
    if (q == TreeQuality::kFailed) {
      DrawCross(c, x, y, 4, kFailed);
      continue;
    }
    const double radius = StemMapRadiusPx(r->dbh_cm, size_px);
    c.Circle(x, y, radius, q == TreeQuality::kOk ? kOk : kFlagged, true);
    c.Circle(x, y, radius, kInk, false);
  }
  // Flagged and failed trees carry their tree_id, to be found from the
  // report's table; labels last, so no circle covers them.
  for (const TreeRow* r : order) {
    const TreeQuality q = ClassifyTree(*r);
    if (q == TreeQuality::kOk || !std::isfinite(r->x_m) || !std::isfinite(r->y_m)) continue;
    const double radius = q == TreeQuality::kFailed ? 4 : StemMapRadiusPx(r->dbh_cm, size_px);
    c.Text(std::to_string(r->tree_id), f.PixelX(r->x_m) + radius + 2, f.PixelY(r->y_m) + kLabelPx / 2 - 1,
           kLabelPx - 1, kInk);
  }
  c.Line(0, f.height_px, c.Width(), f.height_px, kInk);
  DrawLegend(c, f, f.height_px, n_ok, n_flagged, n_failed);
  DrawScaleBar(c, f, f.height_px);
  DrawNorthArrow(c, f);
  return c.Png();
}

}  // namespace forestinv::report
