#pragma once
// report.html: one self-contained HTML5 file a forester opens offline — the
// headline figures, the charts inlined as data: URIs, the flagged trees with
// their reasons, the DBH class table, and the run's settings, timings and
// quality figures. Inline CSS, no scripts, no reference to any other file or
// to the network.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "forestinv/report/plot_stats.hpp"
#include "forestinv/report/tree_table.hpp"

namespace forestinv::report {

struct HtmlReportInput {
  std::string title = "Forest inventory";
  std::string subtitle;  // a line under the title (survey, date, version); may be empty
  std::vector<TreeRow> trees;
  PlotStats stats;
  // PNG bytes; an empty image is left out.
  std::vector<uint8_t> stem_map_png, dbh_histogram_png, height_dbh_png;
  // The run's figures, one section per top-level key, in the given order (an
  // ordered_json keeps it), e.g. {"Timings (s)": {"odometry": 41.2, ...},
  // "Settings": <config.resolved.json>}. Nested objects are flattened to
  // dotted keys ("cluster.eps_m"); arrays are shown as JSON.
  nlohmann::ordered_json run_info = nlohmann::ordered_json::object();
};

std::string HtmlReport(const HtmlReportInput& input);

// Text safe in HTML content and attribute values (& < > " ' escaped).
std::string HtmlEscape(const std::string& text);

}  // namespace forestinv::report
