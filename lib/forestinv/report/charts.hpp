#pragma once
// The report's statistical charts as PNG bytes (canvas.hpp says why PNG): the
// DBH class histogram and the height–DBH scatter. The stem map is in
// stem_map.hpp. Same inputs, same bytes.
#include <cstdint>
#include <string>
#include <vector>

#include "forestinv/report/plot_stats.hpp"
#include "forestinv/report/tree_table.hpp"

namespace forestinv::report {

struct ChartSize {
  int width_px = 640;
  int height_px = 400;
};

// Round tick values (1, 2 or 5 × 10^k apart) covering [lo, hi] with at most
// max_ticks ticks: the first at or below lo, the last at or above hi. An empty
// or reversed range gives the ticks of [lo, lo + 1].
std::vector<double> NiceTicks(double lo, double hi, int max_ticks);
// A tick label: the value with as many decimals as `step` needs ("12.5", "20").
std::string TickLabel(double value, double step);

// Trees per DBH class: a bar per class of stats.dbh_classes over its [lower,
// upper) on the DBH axis, its height the class's tree count. Without classes
// the axes carry "no trees".
std::vector<uint8_t> DbhHistogramPng(const PlotStats& stats, const ChartSize& size = {});

// Height over DBH for every tree that is not failed and has a finite height:
// "ok" trees as filled dots, flagged ones as hollow orange rings.
std::vector<uint8_t> HeightDbhScatterPng(const std::vector<TreeRow>& rows, const ChartSize& size = {});

}  // namespace forestinv::report
