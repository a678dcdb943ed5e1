#include "forestinv/report/charts.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "forestinv/report/canvas.hpp"
#include "forestinv/report/chart_style.hpp"

namespace forestinv::report {

namespace {

using namespace chart_style;

// The plotting frame inside a chart: data ranges mapped to pixels.
struct Frame {
  double left_px, top_px, right_px, bottom_px;
  double x_lo, x_hi, y_lo, y_hi;
  double X(double x) const { return left_px + (x - x_lo) / (x_hi - x_lo) * (right_px - left_px); }
  double Y(double y) const { return bottom_px - (y - y_lo) / (y_hi - y_lo) * (bottom_px - top_px); }
};

// Axes with grid lines at the ticks, tick labels, axis titles and the chart
// title; returns the frame that maps data to pixels.
Frame DrawAxes(Canvas& c, const std::string& title, const std::string& x_title, const std::string& y_title,
               const std::vector<double>& x_ticks, const std::vector<double>& y_ticks) {
  Frame f{62,
          36,
          c.Width() - 18.0,
          c.Height() - 46.0,
          x_ticks.front(),
          x_ticks.back(),
          y_ticks.front(),
          y_ticks.back()};
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1;
  const double y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1;
  for (double t : x_ticks) {
    c.Line(f.X(t), f.top_px, f.X(t), f.bottom_px, kGrid);
    c.Text(TickLabel(t, x_step), f.X(t), f.bottom_px + 16, kLabelPx, kInk, Align::kCentre);
  }
  for (double t : y_ticks) {
    c.Line(f.left_px, f.Y(t), f.right_px, f.Y(t), kGrid);
    c.Text(TickLabel(t, y_step), f.left_px - 6, f.Y(t) + kLabelPx / 2, kLabelPx, kInk, Align::kRight);
  }
  c.Line(f.left_px, f.bottom_px, f.right_px, f.bottom_px, kInk);
  c.Line(f.left_px, f.top_px, f.left_px, f.bottom_px, kInk);
  c.Text(title, c.Width() / 2.0, 22, kTitlePx, kInk, Align::kCentre);
  c.Text(x_title, (f.left_px + f.right_px) / 2, c.Height() - 10.0, kLabelPx + 1, kInk, Align::kCentre);
  c.Text(y_title, 8, f.top_px - 12, kLabelPx + 1, kInk, Align::kLeft);
  return f;
}

void NoData(Canvas& c, const Frame& f) {
  c.Text("no trees", (f.left_px + f.right_px) / 2, (f.top_px + f.bottom_px) / 2, kTitlePx, kInk,
         Align::kCentre);
}

}  // namespace

std::vector<double> NiceTicks(double lo, double hi, int max_ticks) {
  if (!std::isfinite(lo)) lo = 0;
  if (!std::isfinite(hi) || !(hi > lo)) hi = lo + 1;
  max_ticks = std::max(max_ticks, 2);
  const double raw = (hi - lo) / (max_ticks - 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    const double s = m * magnitude;
    const double first = std::floor(lo / s + 1e-9), last = std::ceil(hi / s - 1e-9);
    if (last - first + 1 <= max_ticks) {
      step = s;
      break;
    }
  }
  std::vector<double> ticks;
  const double first = std::floor(lo / step + 1e-9), last = std::ceil(hi / step - 1e-9);
  for (double k = first; k <= last + 0.5; ++k) ticks.push_back(k * step == 0 ? 0.0 : k * step);
  return ticks;
}

std::string TickLabel(double value, double step) {
  int decimals = 0;
  while (decimals < 6 &&
         std::abs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) > 1e-6) {
    ++decimals;
  }
  std::string s = fmt::format("{:.{}f}", value, decimals);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::vector<uint8_t> DbhHistogramPng(const PlotStats& stats, const ChartSize& size) {
  Canvas c(size.width_px, size.height_px, kWhite);
  const std::vector<DbhClass>& classes = stats.dbh_classes;
  int max_count = 1;
  for (const DbhClass& k : classes) max_count = std::max(max_count, k.count);
  const double x_lo = classes.empty() ? 0 : classes.front().lower_cm;
  const double x_hi = classes.empty() ? 50 : classes.back().upper_cm;
  // Ticks at the class limits when there are few classes, else round values.
  std::vector<double> x_ticks;
  if (!classes.empty() && classes.size() <= 12) {
    for (const DbhClass& k : classes) x_ticks.push_back(k.lower_cm);
    x_ticks.push_back(classes.back().upper_cm);
  } else {
    x_ticks = NiceTicks(x_lo, x_hi, 10);
  }
  std::vector<double> y_ticks = NiceTicks(0, max_count, 8);
  // Counts are whole: no ticks between them.
  if (y_ticks.size() > 1 && y_ticks[1] - y_ticks[0] < 1) y_ticks = NiceTicks(0, std::max(max_count, 2), 3);
  const std::string title =
      fmt::format("DBH classes ({} trees, {:g} cm classes)", stats.n_trees, stats.dbh_class_width_cm);
  const Frame f = DrawAxes(c, title, "DBH (cm)", "trees", x_ticks, y_ticks);
  if (classes.empty()) NoData(c, f);
  for (const DbhClass& k : classes) {
    if (k.count == 0) continue;
    c.Rect(f.X(k.lower_cm) + 1, f.Y(k.count), f.X(k.upper_cm) - 1, f.bottom_px - 1, kBar, true);
    c.Text(std::to_string(k.count), (f.X(k.lower_cm) + f.X(k.upper_cm)) / 2, f.Y(k.count) - 4, kLabelPx - 1,
           kInk, Align::kCentre);
  }
  return c.Png();
}

std::vector<uint8_t> HeightDbhScatterPng(const std::vector<TreeRow>& rows, const ChartSize& size) {
  Canvas c(size.width_px, size.height_px, kWhite);
  const std::vector<TreeRow> sorted = SortedByTreeId(rows);
  std::vector<const TreeRow*> shown;
  double max_dbh = 0, max_height = 0;
  for (const TreeRow& r : sorted) {
    if (ClassifyTree(r) == TreeQuality::kFailed || !std::isfinite(r.height_m)) continue;
    shown.push_back(&r);
    max_dbh = std::max(max_dbh, r.dbh_cm);
    max_height = std::max(max_height, r.height_m);
  }
  const std::vector<double> x_ticks = NiceTicks(0, shown.empty() ? 50 : max_dbh, 8);
  const std::vector<double> y_ticks = NiceTicks(0, shown.empty() ? 30 : max_height, 7);
  const Frame f = DrawAxes(c, fmt::format("Height over DBH ({} trees)", shown.size()), "DBH (cm)",
                           "height (m)", x_ticks, y_ticks);
  if (shown.empty()) NoData(c, f);
  // Flagged trees last, so they stay visible over the ok ones.
  for (const bool flagged : {false, true}) {
    for (const TreeRow* r : shown) {
      if ((ClassifyTree(*r) == TreeQuality::kFlagged) != flagged) continue;
      if (flagged) {
        c.Circle(f.X(r->dbh_cm), f.Y(r->height_m), 3.5, kFlagged, false, 2);
      } else {
        c.Circle(f.X(r->dbh_cm), f.Y(r->height_m), 3.0, kOk, true);
      }
    }
  }
  // Legend, top left inside the frame.
  c.Circle(f.left_px + 14, f.top_px + 12, 3.0, kOk, true);
  c.Text("ok", f.left_px + 22, f.top_px + 16, kLabelPx, kInk);
  c.Circle(f.left_px + 54, f.top_px + 12, 3.5, kFlagged, false, 2);
  c.Text("flagged", f.left_px + 62, f.top_px + 16, kLabelPx, kInk);
  return c.Png();
}

}  // namespace forestinv::report
