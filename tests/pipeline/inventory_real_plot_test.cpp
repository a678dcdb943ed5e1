// Inventory-only runs (segment → normalize-dem → cluster → fit-dbh through
// pipeline::Runner) on real terrestrial scans without truth labels: TreeLS's
// 10 × 10 m pine plot with terrain and its two single-tree clips (a pine and
// a spruce, 2.5 × 2.5 m, heights already above ground), GPL-3 data from the
// TreeLS R package (../shared/data/forest, DESCRIPTION.TreeLS), read in place.
//
// The truth is built here from the raw points, by checks simple enough to
// trust without the pipeline:
//   - a clearly visible stem: a compact blob in a 2-D histogram of the points
//     1–2 m above the lowest point of their 1 m cell, whose column holds
//     points in every 0.5 m band from 0.5 to 4 m (a stem, not a shrub or a
//     low branch). The plot holds 16 (inspected: four planting rows);
//   - its diameter: an algebraic (Kåsa) circle fit to the points 1.2–1.4 m
//     above that lowest point within 0.25 m of the stem, refitted twice on
//     the points within 3 cm of the circle.
// Asserted: every clearly visible stem is found, once; DBH within the range
// a pine stand of these stems has and near the independent fit where that
// fit saw most of the girth; the DBH steady when fit_dbh.slice_thickness_m
// changes; heights inside the cloud's z range.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "forestinv/io/cloud_file.hpp"
#include "forestinv/pipeline/runner.hpp"
#include "forestinv/pipeline/stages.hpp"
#include "forestinv/pipeline/stages/fit_dbh_stage.hpp"
#include "support/test_support.hpp"

namespace forestinv::pipeline {
namespace {

using ::forestinv::testing::ReadFile;
using ::forestinv::testing::ScratchDir;

constexpr double kPi = 3.14159265358979323846;
constexpr double kMatchRadiusM = 0.3;  // a found tree this close to a visible stem is that stem
const std::vector<double> kThicknessesM = {0.06, 0.1, 0.15};

using CellKey = std::pair<int64_t, int64_t>;
CellKey CellOf(const Eigen::Vector3d& p, double size_m) {
  return {static_cast<int64_t>(std::floor(p.x() / size_m)), static_cast<int64_t>(std::floor(p.y() / size_m))};
}

// Lowest z of every 1 m cell: the ground under a stem, near enough for
// picking heights 1–2 m and 1.2–1.4 m above it.
class LowestPoints {
 public:
  explicit LowestPoints(const PointCloud& cloud) {
    for (const auto& p : cloud.xyz) {
      auto [it, added] = low_.emplace(CellOf(p, 1.0), p.z());
      if (!added) it->second = std::min(it->second, p.z());
    }
  }
  double HeightOf(const Eigen::Vector3d& p) const { return p.z() - low_.at(CellOf(p, 1.0)); }

 private:
  std::map<CellKey, double> low_;
};

struct CircleFit {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius_m = 0;
  double arc_deg = 0;  // angle spanned by the points (360 − the widest gap)
  double rms_m = 0;    // of the points' distances to the circle
  int points = 0;
};

// Kåsa's fit: x² + y² = a·x + b·y + c, linear least squares, about the mean.
CircleFit KasaFit(const std::vector<Eigen::Vector2d>& pts) {
  CircleFit f;
  f.points = static_cast<int>(pts.size());
  if (pts.size() < 5) return f;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::MatrixXd a(pts.size(), 3);
  Eigen::VectorXd b(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d q = pts[i] - mean;
    a.row(static_cast<Eigen::Index>(i)) << q.x(), q.y(), 1.0;
    b[static_cast<Eigen::Index>(i)] = q.squaredNorm();
  }
  const Eigen::Vector3d s = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d c(s[0] / 2, s[1] / 2);
  f.centre = mean + c;
  f.radius_m = std::sqrt(s[2] + c.squaredNorm());
  std::vector<double> angle;
  for (const auto& p : pts) angle.push_back(std::atan2(p.y() - f.centre.y(), p.x() - f.centre.x()));
  std::sort(angle.begin(), angle.end());
  double gap = angle.front() + 2 * kPi - angle.back();
  for (size_t i = 1; i < angle.size(); ++i) gap = std::max(gap, angle[i] - angle[i - 1]);
  f.arc_deg = (2 * kPi - gap) * 180 / kPi;
  double sum_sq = 0;
  for (const auto& p : pts) sum_sq += std::pow((p - f.centre).norm() - f.radius_m, 2);
  f.rms_m = std::sqrt(sum_sq / static_cast<double>(pts.size()));
  return f;
}

// The diameter of the stem near `centre` from the raw points 1.2–1.4 m up.
CircleFit BreastHeightCircle(const PointCloud& cloud, const LowestPoints& low,
                             const Eigen::Vector2d& centre) {
  std::vector<Eigen::Vector2d> slice;
  for (const auto& p : cloud.xyz) {
    if ((p.head<2>() - centre).norm() > 0.25) continue;
    const double h = low.HeightOf(p);
    if (h >= 1.2 && h < 1.4) slice.push_back(p.head<2>());
  }
  CircleFit f = KasaFit(slice);
  for (int pass = 0; pass < 2 && f.points >= 5; ++pass) {
    std::vector<Eigen::Vector2d> near;
    for (const auto& q : slice) {
      if (std::abs((q - f.centre).norm() - f.radius_m) < 0.03) near.push_back(q);
    }
    f = KasaFit(near);
  }
  return f;
}

// Clearly visible stems (see the file comment): centres of the compact,
// vertically continuous blobs of the 1–2 m histogram.
std::vector<Eigen::Vector2d> VisibleStems(const PointCloud& cloud, const LowestPoints& low) {
  constexpr double kCellM = 0.2;
  std::map<CellKey, int> count;
  for (const auto& p : cloud.xyz) {
    const double h = low.HeightOf(p);
    if (h >= 1.0 && h <= 2.0) ++count[CellOf(p, kCellM)];
  }
  std::map<CellKey, bool> seen;
  std::vector<Eigen::Vector2d> stems;
  for (const auto& [start, n0] : count) {
    if (n0 < 20 || seen[start]) continue;
    std::vector<CellKey> todo = {start}, cells;
    seen[start] = true;
    while (!todo.empty()) {
      const CellKey c = todo.back();
      todo.pop_back();
      cells.push_back(c);
      for (int64_t dx = -1; dx <= 1; ++dx) {
        for (int64_t dy = -1; dy <= 1; ++dy) {
          const CellKey d{c.first + dx, c.second + dy};
          const auto it = count.find(d);
          if (it != count.end() && it->second >= 20 && !seen[d]) {
            seen[d] = true;
            todo.push_back(d);
          }
        }
      }
    }
    int points = 0;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (const auto& c : cells) {
      const int n = count[c];
      points += n;
      centre += n * kCellM *
                Eigen::Vector2d(static_cast<double>(c.first) + 0.5, static_cast<double>(c.second) + 0.5);
    }
    centre /= points;
    double extent = 0;
    for (const auto& c : cells) {
      extent = std::max(extent, (kCellM * Eigen::Vector2d(static_cast<double>(c.first) + 0.5,
                                                          static_cast<double>(c.second) + 0.5) -
                                 centre)
                                    .norm());
    }
    if (points < 100 || extent > 0.5) continue;  // a speck, or a crown or shrub wider than a stem
    int bands[7] = {0, 0, 0, 0, 0, 0, 0};        // 0.5 m bands from 0.5 to 4 m
    for (const auto& p : cloud.xyz) {
      if ((p.head<2>() - centre).norm() > 0.3) continue;
      const double h = low.HeightOf(p);
      if (h >= 0.5 && h < 4.0) ++bands[static_cast<int>((h - 0.5) / 0.5)];
    }
    if (*std::min_element(bands, bands + 7) >= 20) stems.push_back(centre);
  }
  return stems;
}

struct Tree {
  trees::StemFit fit;
  Eigen::Vector2d xy;  // the breast-height centre, or the base when there is none
};

std::vector<Tree> ReadTrees(const std::string& work_dir) {
  const std::string path = work_dir + "/fit-dbh/stems.json";
  std::vector<Tree> out;
  for (const auto& f : StemFitsFromJson(nlohmann::json::parse(ReadFile(path)), path)) {
    const Eigen::Vector3d& at =
        std::isfinite(f.breast_height_centre_m.x()) ? f.breast_height_centre_m : f.base_m;
    out.push_back({f, at.head<2>()});
  }
  return out;
}

config::Config ConfigWithThickness(double thickness_m) {
  return config::ResolveConfig(
      "", {"general.threads=2", "fit_dbh.slice_thickness_m=" + std::to_string(thickness_m)});
}

// Index of the tree nearest `xy` within kMatchRadiusM, or -1.
int NearestTree(const std::vector<Tree>& found, const Eigen::Vector2d& xy) {
  int best = -1;
  double best_d = kMatchRadiusM;
  for (size_t k = 0; k < found.size(); ++k) {
    const double d = (found[k].xy - xy).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(k);
    }
  }
  return best;
}

// One real file: the raw cloud, its independent checks, and the pipeline's
// trees at each slice thickness (fit-dbh rerun on the same work directory).
struct RealRun {
  std::string name;
  PointCloud cloud;
  std::vector<std::vector<Tree>> by_thickness;  // kThicknessesM order
  std::vector<std::vector<std::string>> ran;
};

RealRun RunOn(const ScratchDir& dir, const std::string& name, const std::string& path) {
  RealRun r;
  r.name = name;
  r.cloud = io::ReadPointCloud(path);
  RunRequest request;
  request.work_dir = dir / ("work_" + name);
  request.log_path = path;
  request.to = "fit-dbh";
  // Default thickness first (the full run), then the others: fit-dbh only.
  std::vector<std::vector<Tree>> trees(kThicknessesM.size());
  std::vector<std::vector<std::string>> ran(kThicknessesM.size());
  for (size_t k : {size_t{1}, size_t{0}, size_t{2}}) {
    ran[k] = Runner(Stages(), ConfigWithThickness(kThicknessesM[k])).Run(request).ran;
    trees[k] = ReadTrees(request.work_dir);
  }
  r.by_thickness = std::move(trees);
  r.ran = std::move(ran);
  return r;
}

class InventoryRealPlotTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir();
    for (const char* name : {"treels_pine_plot", "treels_pine", "treels_spruce"}) {
      const std::string path = ::forestinv::testing::SharedDataPath(std::string("forest/") + name + ".las");
      if (!path.empty()) runs_[name] = RunOn(*dir_, name, path);
    }
  }
  static void TearDownTestSuite() {
    runs_.clear();
    delete dir_;
  }
  static const RealRun* Get(const std::string& name) { return runs_.count(name) ? &runs_.at(name) : nullptr; }
  static ScratchDir* dir_;
  static std::map<std::string, RealRun> runs_;
};
ScratchDir* InventoryRealPlotTest::dir_ = nullptr;
std::map<std::string, RealRun> InventoryRealPlotTest::runs_;

// Skips the test when ../shared lacks the file; else `var` is its run.
#define REQUIRE_RUN(name, var)                                                    \
  std::string shared_path_;                                                       \
  FORESTINV_REQUIRE_SHARED(std::string("forest/") + name + ".las", shared_path_); \
  const RealRun* var = Get(name);                                                 \
  ASSERT_NE(var, nullptr)

TEST_F(InventoryRealPlotTest, ChangingTheSliceThicknessRerunsFitDbhOnly) {
  REQUIRE_RUN("treels_pine_plot", run);
  EXPECT_EQ(run->ran[1], (std::vector<std::string>{"segment", "normalize-dem", "cluster", "fit-dbh"}));
  EXPECT_EQ(run->ran[0], (std::vector<std::string>{"fit-dbh"}));
  EXPECT_EQ(run->ran[2], (std::vector<std::string>{"fit-dbh"}));
}

// Every clearly visible stem of the plot has a tree within 0.3 m, and no stem
// is counted twice (two trees within 0.3 m of each other). Measured: 16 of 16,
// no double. The three thinnest stems fill the 0.2 m PCA ball as a round tube
// (segment's tube rule finds them); one stem seen from opposite sides with its
// middle hidden is joined as two arcs of one circle (cluster).
TEST_F(InventoryRealPlotTest, PinePlotFindsEveryClearlyVisibleStemOnce) {
  REQUIRE_RUN("treels_pine_plot", run);
  const LowestPoints low(run->cloud);
  const std::vector<Eigen::Vector2d> visible = VisibleStems(run->cloud, low);
  const std::vector<Tree>& found = run->by_thickness[1];
  std::printf("%zu clearly visible stems, %zu trees found\n", visible.size(), found.size());
  // The independent check itself: the plot's four rows hold 16 stems.
  EXPECT_GE(visible.size(), 15u);
  EXPECT_LE(visible.size(), 18u);
  int missed = 0;
  for (const auto& v : visible) {
    const int k = NearestTree(found, v);
    const CircleFit c = BreastHeightCircle(run->cloud, low, v);
    std::printf("stem at (%.2f, %.2f): independent DBH %.1f cm over %.0f deg -> %s\n", v.x(), v.y(),
                200 * c.radius_m, c.arc_deg,
                k < 0
                    ? "NOT FOUND"
                    : ("tree " + std::to_string(found[k].fit.tree_id) + " " + found[k].fit.quality).c_str());
    if (k < 0) ++missed;
    EXPECT_GE(k, 0) << "visible stem at (" << v.x() << ", " << v.y() << ") not found";
  }
  std::printf("%d of %zu visible stems missed\n", missed, visible.size());
  for (size_t a = 0; a < found.size(); ++a) {
    for (size_t b = a + 1; b < found.size(); ++b) {
      EXPECT_GT((found[a].xy - found[b].xy).norm(), kMatchRadiusM)
          << "trees " << found[a].fit.tree_id << " and " << found[b].fit.tree_id << " are one stem";
    }
  }
}

// Pines of this stand measure 13–30 cm by the independent fit, but for one:
// the stem at (0.46, 8.29) is a ring of ~9 cm at 1.1–1.5 m (inspected), read
// 8.3 cm by fit-dbh and 18 cm by the crude fit (RMS 10 mm: it takes in the
// junk beside the ring). So every DBH the pipeline gives lies in 7–60 cm
// (7 cm: the smallest tree an inventory counts), and an "ok" tree whose independent fit saw
// at least 240° of a clean slice (RMS ≤ 8 mm: no branch whorl in it) agrees
// with it within 2 cm. The independent fit is crude — a 0.2 m slice cut
// horizontally at a height above the cell's lowest point, no bias correction —
// hence 2 cm; where both are sound they agreed within 0.7 cm (measured).
TEST_F(InventoryRealPlotTest, PinePlotDbhPlausibleAndNearAnIndependentFit) {
  REQUIRE_RUN("treels_pine_plot", run);
  const LowestPoints low(run->cloud);
  const std::vector<Tree>& found = run->by_thickness[1];
  int with_dbh = 0;
  for (const Tree& t : found) {
    if (!std::isfinite(t.fit.dbh_m)) continue;
    ++with_dbh;
    const CircleFit c = BreastHeightCircle(run->cloud, low, t.xy);
    std::printf(
        "tree %d at (%.2f, %.2f): DBH %.2f cm %s (arc %.0f deg); independent %.2f cm over %.0f deg, rms %.1f "
        "mm\n",
        t.fit.tree_id, t.xy.x(), t.xy.y(), 100 * t.fit.dbh_m, t.fit.quality.c_str(), t.fit.arc_coverage_deg,
        200 * c.radius_m, c.arc_deg, 1e3 * c.rms_m);
    EXPECT_GE(100 * t.fit.dbh_m, 7.0) << "tree " << t.fit.tree_id;
    EXPECT_LE(100 * t.fit.dbh_m, 60.0) << "tree " << t.fit.tree_id;
    if (t.fit.ok && c.arc_deg >= 240 && c.rms_m <= 0.008) {
      EXPECT_NEAR(100 * t.fit.dbh_m, 200 * c.radius_m, 2.0) << "tree " << t.fit.tree_id;
    }
  }
  EXPECT_GE(with_dbh, 1);
}

// The DBH of a tree that is "ok" at every thickness moves by at most 1.1 cm
// between 0.06, 0.1 and 0.15 m slices (measured: at most 1.06 cm on the plot,
// 0.02 cm on the single pine). The 1.06 is tree 16, seen from one side (arc
// 181–204°): since stem tracking (segment.stem_tracking) labels its foot
// trunk its axis moved by 0.09° and its 0.15 m DBH went 23.44 -> 22.73 cm,
// towards the independent fit's 22.2 cm, while the 0.1 m one stayed 23.73;
// before, 0.71 cm at most. Thin slices of these sparse scans leave some
// stems few points, so only a floor on the trees ok at every thickness: 5 on
// the plot (8 measured), the single pine.
TEST_F(InventoryRealPlotTest, DbhSteadyWhenTheSliceThicknessChanges) {
  for (const char* name : {"treels_pine_plot", "treels_pine"}) {
    std::string shared_path;
    FORESTINV_REQUIRE_SHARED(std::string("forest/") + name + ".las", shared_path);
    ASSERT_NE(Get(name), nullptr);
    const RealRun& run = *Get(name);
    const std::vector<Tree>& base = run.by_thickness[1];
    int ok_everywhere = 0;
    for (const Tree& t : base) {
      std::printf("%s tree %d:", name, t.fit.tree_id);
      bool ok = true;
      std::vector<double> dbh_cm;
      for (size_t k = 0; k < kThicknessesM.size(); ++k) {
        const auto& list = run.by_thickness[k];
        const auto it = std::find_if(list.begin(), list.end(),
                                     [&](const Tree& o) { return o.fit.tree_id == t.fit.tree_id; });
        ASSERT_NE(it, list.end()) << "tree ids change with fit_dbh options: tree " << t.fit.tree_id;
        std::printf(" %.2f m: %.2f cm %s;", kThicknessesM[k], 100 * it->fit.dbh_m, it->fit.quality.c_str());
        ok = ok && it->fit.ok;
        dbh_cm.push_back(100 * it->fit.dbh_m);
      }
      std::printf("\n");
      if (!ok) continue;
      ++ok_everywhere;
      const auto [lo, hi] = std::minmax_element(dbh_cm.begin(), dbh_cm.end());
      EXPECT_LE(*hi - *lo, 1.1) << name << " tree " << t.fit.tree_id;
    }
    EXPECT_GE(ok_everywhere, std::string(name) == "treels_pine" ? 1 : 5) << name;
  }
}

// A tree is no taller than the cloud reaches above its base, and, for these
// scans that reach the crowns, not less than 60 % of that.
TEST_F(InventoryRealPlotTest, HeightsWithinTheCloudsZRange) {
  for (const char* name : {"treels_pine_plot", "treels_pine", "treels_spruce"}) {
    std::string shared_path;
    FORESTINV_REQUIRE_SHARED(std::string("forest/") + name + ".las", shared_path);
    ASSERT_NE(Get(name), nullptr);
    const RealRun& run = *Get(name);
    double top = -INFINITY;
    for (const auto& p : run.cloud.xyz) top = std::max(top, p.z());
    for (const Tree& t : run.by_thickness[1]) {
      const double reach = top - t.fit.base_m.z();
      std::printf("%s tree %d: height %.2f m, cloud reaches %.2f m above its base\n", name, t.fit.tree_id,
                  t.fit.height_m, reach);
      ASSERT_TRUE(std::isfinite(t.fit.height_m)) << name << " tree " << t.fit.tree_id;
      EXPECT_LE(t.fit.height_m, reach + 0.1) << name << " tree " << t.fit.tree_id;
      EXPECT_GE(t.fit.height_m, 0.6 * reach) << name << " tree " << t.fit.tree_id;
    }
  }
}

// Each single-tree clip holds one tree with a visible bole (the pine's seen
// all round; the spruce's, ~25 cm, over ~280° behind live branches down to
// the ground): one tree found there, DBH in 10–60 cm; for the pine, whose
// bole is clean, within 1 cm of the independent fit (spruce branches make
// that fit scatter by centimetres, so it is printed only).
TEST_F(InventoryRealPlotTest, SingleTreeClipsGiveOneTreeEach) {
  for (const char* name : {"treels_pine", "treels_spruce"}) {
    std::string shared_path;
    FORESTINV_REQUIRE_SHARED(std::string("forest/") + name + ".las", shared_path);
    ASSERT_NE(Get(name), nullptr);
    const RealRun& run = *Get(name);
    // The bole: the densest 0.1 m column of the points 0.3–2 m up.
    std::map<CellKey, int> column;
    for (const auto& p : run.cloud.xyz) {
      if (p.z() >= 0.3 && p.z() < 2.0) ++column[CellOf(p, 0.1)];
    }
    const auto densest = std::max_element(column.begin(), column.end(),
                                          [](const auto& a, const auto& b) { return a.second < b.second; });
    ASSERT_NE(densest, column.end());
    // Heights are above the ground already: the clip's lowest point per cell is ground.
    const LowestPoints low(run.cloud);
    const Eigen::Vector2d near(0.1 * (static_cast<double>(densest->first.first) + 0.5),
                               0.1 * (static_cast<double>(densest->first.second) + 0.5));
    const CircleFit c = BreastHeightCircle(run.cloud, low, near);
    const std::vector<Tree>& found = run.by_thickness[1];
    std::printf("%s: independent DBH %.2f cm over %.0f deg at (%.2f, %.2f); %zu tree(s) found\n", name,
                200 * c.radius_m, c.arc_deg, c.centre.x(), c.centre.y(), found.size());
    for (const Tree& t : found) {
      std::printf("  tree %d at (%.2f, %.2f): DBH %.2f cm %s, height %.2f m\n", t.fit.tree_id, t.xy.x(),
                  t.xy.y(), 100 * t.fit.dbh_m, t.fit.quality.c_str(), t.fit.height_m);
    }
    ASSERT_EQ(found.size(), 1u) << name;
    EXPECT_LT((found[0].xy - c.centre).norm(), 0.1) << name;
    EXPECT_GE(100 * found[0].fit.dbh_m, 10.0) << name;
    EXPECT_LE(100 * found[0].fit.dbh_m, 60.0) << name;
    if (std::string(name) == "treels_pine") {
      EXPECT_NEAR(100 * found[0].fit.dbh_m, 200 * c.radius_m, 1.0) << name;
    }
  }
}

}  // namespace
}  // namespace forestinv::pipeline
