// report.html is one self-contained file: no network or file references,
// every image a data: URI of the given PNG, text escaped, the tables present.
#include "forestinv/report/html_report.hpp"

#include <gtest/gtest.h>

#include "forestinv/report/base64.hpp"
#include "forestinv/report/canvas.hpp"

namespace forestinv::report {
namespace {

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

TreeRow Tree(int id, double dbh_cm, const std::string& quality, const std::string& reason = "") {
  TreeRow r;
  r.tree_id = id;
  r.x_m = id;
  r.y_m = 2 * id;
  r.dbh_cm = dbh_cm;
  r.height_m = 20;
  r.quality = quality;
  r.quality_reason = reason;
  return r;
}

HtmlReportInput Input() {
  HtmlReportInput in;
  in.title = "Plot <7> & co";
  in.trees = {Tree(1, 30, "ok"), Tree(2, 25, "partial_arc", "inliers span 95 deg <min 120>"),
              Tree(3, NAN, "few_points", "12 trunk points")};
  in.stats = ComputePlotStats(in.trees, ResolvePlotArea({0, 0, 100, 0, 100, 100, 0, 100}, {}), {});
  Canvas a(30, 20, Rgb{0, 128, 0}), b(40, 10, Rgb{0, 0, 128});
  in.stem_map_png = a.Png();
  in.dbh_histogram_png = b.Png();
  in.height_dbh_png = {};  // left out
  in.run_info["Timings (s)"] = {{"odometry", 41.25}, {"fit-dbh", 2.5}};
  in.run_info["Settings"] = {{"cluster", {{"eps_m", 0.12}, {"min_points", 6}}},
                             {"input", {{"topic", "/points"}}}};
  return in;
}

TEST(HtmlReportTest, SelfContained) {
  const HtmlReportInput in = Input();
  const std::string html = HtmlReport(in);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>\n<html lang=\"en\">", 0), 0u);
  EXPECT_NE(html.find("<meta charset=\"utf-8\">"), std::string::npos);
  EXPECT_EQ(Count(html, "http://"), 0u);
  EXPECT_EQ(Count(html, "https://"), 0u);
  EXPECT_EQ(Count(html, "<script"), 0u);
  EXPECT_EQ(Count(html, "<link"), 0u);
  EXPECT_EQ(Count(html, "url("), 0u);
  // Two images given, two shown, each exactly the data: URI of its PNG.
  EXPECT_EQ(Count(html, "<img "), 2u);
  EXPECT_EQ(Count(html, "<img src=\"data:image/png;base64,"), 2u);
  EXPECT_NE(html.find("<img src=\"" + DataUri("image/png", in.stem_map_png) + "\""), std::string::npos);
  EXPECT_NE(html.find("<img src=\"" + DataUri("image/png", in.dbh_histogram_png) + "\""), std::string::npos);
  // Balanced structure.
  EXPECT_EQ(Count(html, "<table>"), Count(html, "</table>"));
  EXPECT_EQ(Count(html, "<tr>"), Count(html, "</tr>"));
  EXPECT_EQ(Count(html, "<h2>"), Count(html, "</h2>"));
  EXPECT_EQ(Count(html, "<div"), Count(html, "</div>"));
  EXPECT_EQ(html.substr(html.size() - 8), "</html>\n");
}

TEST(HtmlReportTest, FiguresTablesAndEscaping) {
  const std::string html = HtmlReport(Input());
  EXPECT_NE(html.find("<title>Plot &lt;7&gt; &amp; co</title>"), std::string::npos);
  // Two trees counted on 1 ha (the failed one is not): 2 stems/ha; BA
  // π/4 · (0.09 + 0.0625) = 0.1198 m²/ha; QMD √((900 + 625)/2) = 27.6 cm.
  EXPECT_NE(html.find("<div class=\"v\">2</div><div class=\"l\">stems / ha"), std::string::npos);
  EXPECT_NE(html.find("<div class=\"v\">0.1</div><div class=\"l\">basal area"), std::string::npos);
  EXPECT_NE(html.find("<div class=\"v\">27.6</div><div class=\"l\">quadratic mean DBH"), std::string::npos);
  EXPECT_NE(html.find("<div class=\"v\">1.000</div><div class=\"l\">plot area (ha, boundary)"),
            std::string::npos);
  // The flagged and the failed tree with their (escaped) reasons; not the ok one.
  EXPECT_NE(html.find("Flagged and failed trees (2)"), std::string::npos);
  EXPECT_NE(html.find("inliers span 95 deg &lt;min 120&gt;"), std::string::npos);
  EXPECT_NE(html.find("12 trunk points"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"failed\">failed</td><td>few_points</td>"), std::string::npos);
  // DBH classes (5 cm): [25, 30) and [30, 35), one tree each.
  EXPECT_NE(html.find("<td class=\"n\">25.0</td><td class=\"n\">30.0</td><td class=\"n\">1</td>"),
            std::string::npos);
  // The run's figures, flattened.
  EXPECT_NE(html.find("<h2>Timings (s)</h2>"), std::string::npos);
  EXPECT_NE(html.find("<tr><th>odometry</th><td>41.25</td></tr>"), std::string::npos);
  EXPECT_NE(html.find("<tr><th>cluster.eps_m</th><td>0.12</td></tr>"), std::string::npos);
  EXPECT_NE(html.find("<tr><th>input.topic</th><td>/points</td></tr>"), std::string::npos);
  EXPECT_LT(html.find("<h2>Timings (s)</h2>"), html.find("<h2>Settings</h2>"));  // given order
}

TEST(HtmlReportTest, NoTreesStillAReport) {
  HtmlReportInput in;
  in.stats = ComputePlotStats({}, ResolvePlotArea({}, {}), {});
  const std::string html = HtmlReport(in);
  EXPECT_NE(html.find("No trees counted."), std::string::npos);
  EXPECT_NE(html.find("Flagged and failed trees (0)"), std::string::npos);
  EXPECT_EQ(Count(html, "<img"), 0u);
  EXPECT_EQ(html.substr(html.size() - 8), "</html>\n");
}

TEST(HtmlReportTest, Escape) {
  EXPECT_EQ(HtmlEscape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(HtmlEscape("\xc2\xb0 plain"), "\xc2\xb0 plain");
}

}  // namespace
}  // namespace forestinv::report
