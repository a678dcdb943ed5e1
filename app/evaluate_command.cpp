// `forestinv evaluate inventory|trajectory` (segmentation: evaluate_segmentation_command.cpp): outputs against ground truth.
// Reading the files and printing are here; the figures come from eval/.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/core/geodesy.hpp"
#include "forestinv/eval/inventory_match.hpp"
#include "forestinv/eval/trajectory_metrics.hpp"
#include "forestinv/io/csv_reader.hpp"
#include "forestinv/io/csv_writer.hpp"
#include "forestinv/pipeline/evaluate_segmentation.hpp"

namespace forestinv::app {
namespace {

struct InventoryArgs {
  std::string trees_path, truth_path, matches_path;
  // Trees standing in the plot that the inventory does not count (the
  // simulator's saplings.csv): an estimate on one is ignored.
  std::vector<std::string> uncounted_paths;
  // The survey's estimated and true trajectories: the trees are moved into
  // the truth frame with the trajectories' alignment (a SLAM map starts in
  // its own frame).
  std::string estimate_trajectory_path, truth_trajectory_path;
  // Match by the latitude_deg/longitude_deg columns of every file instead of
  // x_m, y_m: the absolute accuracy of a georeferenced (GNSS) inventory.
  bool geodetic = false;
  eval::InventoryMatchOptions options;
  bool json = false;
};

struct TrajectoryArgs {
  std::string estimate_path, truth_path;
  eval::TrajectoryEvalOptions options;
  double max_time_gap_s = 0.1;
  bool no_align = false;
  bool json = false;
};

// Trees from a trees.csv (ours) or the simulator's truth trees.csv: both have
// tree_id, x_m, y_m, dbh_cm; height_m, quality and visible_fraction are used
// when present.
std::vector<eval::EstimatedTree> ReadEstimatedTrees(const std::string& path) {
  const io::CsvTable t = io::CsvTable::Read(path);
  const auto id = t.Integers("tree_id");
  const auto x = t.Doubles("x_m"), y = t.Doubles("y_m"), dbh = t.Doubles("dbh_cm");
  const auto height = t.DoublesOr("height_m", std::nan(""));
  const auto quality =
      t.HasColumn("quality") ? t.Strings("quality") : std::vector<std::string>(t.NumRows(), "ok");
  std::vector<eval::EstimatedTree> trees(t.NumRows());
  for (size_t r = 0; r < trees.size(); ++r) {
    trees[r] = {id[r], x[r], y[r], dbh[r], height[r], quality[r]};
  }
  return trees;
}

std::vector<eval::TruthTree> ReadTruthTrees(const std::string& path) {
  const io::CsvTable t = io::CsvTable::Read(path);
  const auto id = t.Integers("tree_id");
  const auto x = t.Doubles("x_m"), y = t.Doubles("y_m"), dbh = t.Doubles("dbh_cm");
  const auto height = t.DoublesOr("height_m", std::nan(""));
  const auto visible = t.DoublesOr("visible_fraction", std::nan(""));
  std::vector<eval::TruthTree> trees(t.NumRows());
  for (size_t r = 0; r < trees.size(); ++r) {
    if (!std::isfinite(x[r]) || !std::isfinite(y[r])) {
      throw Error(path + ":" + std::to_string(t.LineOf(r)) + ": truth tree without a position");
    }
    trees[r] = {id[r], x[r], y[r], dbh[r], height[r], visible[r]};
  }
  return trees;
}

std::string IdList(const std::vector<int64_t>& ids) {
  std::string out;
  for (size_t k = 0; k < ids.size() && k < 20; ++k) out += (k ? ", " : "") + std::to_string(ids[k]);
  if (ids.size() > 20) out += fmt::format(", … ({} more)", ids.size() - 20);
  return out;
}

void WriteMatches(const std::string& path, const std::vector<eval::EstimatedTree>& est,
                  const std::vector<eval::TruthTree>& truth, const eval::InventoryMatchResult& r) {
  io::CsvWriter csv(path, {"tree_id", "truth_id", "status", "distance_m", "dbh_cm", "truth_dbh_cm",
                           "dbh_error_cm", "height_error_m"});
  const double nan = std::nan("");
  for (const auto& m : r.matches) {
    csv.Add(est[m.estimate_index].tree_id).Add(truth[m.truth_index].tree_id);
    csv.Add(m.kind == eval::MatchKind::kTruePositive ? "matched" : "ignored").Add(m.distance_m, 3);
    csv.Add(est[m.estimate_index].dbh_cm, 2).Add(truth[m.truth_index].dbh_cm, 2).Add(m.dbh_error_cm, 2);
    csv.Add(m.height_error_m, 2);
    csv.EndRow();
  }
  for (int t : r.missed_truth) {
    csv.Add("").Add(truth[t].tree_id).Add("missed").Add(nan, 3).Add(nan, 2).Add(truth[t].dbh_cm, 2);
    csv.Add(nan, 2).Add(nan, 2);
    csv.EndRow();
  }
  for (int e : r.false_positive_estimates) {
    csv.Add(est[e].tree_id).Add("").Add("false_positive").Add(nan, 3).Add(est[e].dbh_cm, 2).Add(nan, 2);
    csv.Add(nan, 2).Add(nan, 2);
    csv.EndRow();
  }
  csv.Close();
}

// Moves the estimated trees (x, y at breast height over z_base_m) into the
// truth frame by the SE(3) alignment of the estimated trajectory to the true one.
void AlignTrees(const InventoryArgs& a, std::vector<eval::EstimatedTree>* trees) {
  const eval::TrajectoryMetrics m =
      eval::EvaluateTrajectory(pipeline::ReadTimedPoses(a.estimate_trajectory_path),
                               pipeline::ReadTimedPoses(a.truth_trajectory_path));
  const auto z_base = io::CsvTable::Read(a.trees_path).DoublesOr("z_base_m", 0.0);
  for (size_t i = 0; i < trees->size(); ++i) {
    eval::EstimatedTree& t = (*trees)[i];
    const double z = std::isfinite(z_base[i]) ? z_base[i] + 1.3 : 0.0;
    const Eigen::Vector3d p = m.alignment.Apply(Eigen::Vector3d(t.x_m, t.y_m, z));
    t.x_m = p.x();
    t.y_m = p.y();
  }
}

// Replaces each tree's x_m, y_m by the east and north (m) of its
// latitude_deg/longitude_deg in the ENU frame `frame` (NaN where a row has
// none; a file without the columns is an error).
template <class Tree>
void PlaceGeodetic(const std::string& path, const LocalTangentFrame& frame, std::vector<Tree>* trees) {
  const io::CsvTable t = io::CsvTable::Read(path);
  if (!t.HasColumn("latitude_deg") || !t.HasColumn("longitude_deg")) {
    throw Error(path + ": no latitude_deg/longitude_deg columns (--geodetic needs a georeferenced inventory)");
  }
  const auto lat = t.Doubles("latitude_deg"), lon = t.Doubles("longitude_deg");
  for (size_t r = 0; r < trees->size(); ++r) {
    Tree& tree = (*trees)[r];
    if (!std::isfinite(lat[r]) || !std::isfinite(lon[r])) {
      tree.x_m = tree.y_m = std::nan("");
      continue;
    }
    const Eigen::Vector3d enu = frame.EnuFromGeodetic({lat[r], lon[r], frame.Origin().altitude_m});
    tree.x_m = enu.x();
    tree.y_m = enu.y();
  }
}

int RunInventory(const InventoryArgs& a) {
  auto est = ReadEstimatedTrees(a.trees_path);
  if (a.estimate_trajectory_path.empty() != a.truth_trajectory_path.empty()) {
    throw Error("evaluate inventory: --estimate-trajectory and --truth-trajectory go together");
  }
  if (a.geodetic && !a.estimate_trajectory_path.empty()) {
    throw Error("evaluate inventory: --geodetic compares absolute positions; it takes no trajectories");
  }
  if (!a.estimate_trajectory_path.empty()) AlignTrees(a, &est);
  auto truth = ReadTruthTrees(a.truth_path);
  std::optional<LocalTangentFrame> frame;
  if (a.geodetic) {
    const io::CsvTable t = io::CsvTable::Read(a.truth_path);
    const auto lat = t.HasColumn("latitude_deg") ? t.Doubles("latitude_deg") : std::vector<double>{};
    const auto lon = t.HasColumn("longitude_deg") ? t.Doubles("longitude_deg") : std::vector<double>{};
    for (size_t r = 0; r < lat.size() && !frame; ++r) {
      if (std::isfinite(lat[r]) && std::isfinite(lon[r])) frame.emplace(Geodetic{lat[r], lon[r], 0.0});
    }
    if (!frame) throw Error(a.truth_path + ": no tree with latitude_deg/longitude_deg (--geodetic)");
    PlaceGeodetic(a.truth_path, *frame, &truth);
    PlaceGeodetic(a.trees_path, *frame, &est);
  }
  const size_t num_truth_rows = truth.size();
  for (const std::string& path : a.uncounted_paths) {
    auto uncounted = ReadTruthTrees(path);
    if (frame) PlaceGeodetic(path, *frame, &uncounted);
    for (eval::TruthTree t : uncounted) {
      t.inventory = false;
      truth.push_back(t);
    }
  }
  const eval::InventoryMatchResult r = eval::MatchInventory(est, truth, a.options);
  const eval::InventoryMetrics& m = r.metrics;
  std::vector<int64_t> missed, false_pos;
  for (int t : r.missed_truth) missed.push_back(truth[t].tree_id);
  for (int e : r.false_positive_estimates) false_pos.push_back(est[e].tree_id);
  if (!a.matches_path.empty()) WriteMatches(a.matches_path, est, truth, r);
  if (a.json) {
    nlohmann::json j;
    j["trees"] = a.trees_path;
    j["truth"] = a.truth_path;
    j["uncounted"] = a.uncounted_paths;
    j["options"] = {{"radius_m", a.options.radius_m},
                    {"geodetic", a.geodetic},
                    {"min_dbh_cm", a.options.min_dbh_cm},
                    {"min_visible_fraction", a.options.min_visible_fraction},
                    {"max_dbh_difference_cm", std::isfinite(a.options.max_dbh_difference_cm)
                                                  ? nlohmann::json(a.options.max_dbh_difference_cm)
                                                  : nlohmann::json(nullptr)},
                    {"dbh_from_ok_only", a.options.dbh_from_ok_only}};
    j["estimated_trees"] = est.size();
    j["truth_trees"] = num_truth_rows;
    j["uncounted_trees"] = truth.size() - num_truth_rows;
    j["metrics"] = {{"num_truth", m.num_truth},
                    {"num_estimated", m.num_estimated},
                    {"true_positives", m.true_positives},
                    {"false_positives", m.false_positives},
                    {"false_negatives", m.false_negatives},
                    {"ignored_estimates", m.ignored_estimates},
                    {"recall", m.recall},
                    {"precision", m.precision},
                    {"f1", m.f1},
                    {"position_rmse_m", m.position_rmse_m},
                    {"num_dbh_pairs", m.num_dbh_pairs},
                    {"dbh_rmse_cm", m.dbh_rmse_cm},
                    {"dbh_bias_cm", m.dbh_bias_cm},
                    {"dbh_mad_cm", m.dbh_mad_cm},
                    {"dbh_relative_accuracy_pct", m.dbh_relative_accuracy_pct},
                    {"num_height_pairs", m.num_height_pairs},
                    {"height_rmse_m", m.height_rmse_m},
                    {"height_bias_m", m.height_bias_m}};
    j["missed_truth_ids"] = missed;
    j["false_positive_ids"] = false_pos;
    nlohmann::json matches = nlohmann::json::array();
    for (const auto& p : r.matches) {
      matches.push_back({{"tree_id", est[p.estimate_index].tree_id},
                         {"truth_id", truth[p.truth_index].tree_id},
                         {"counted", p.kind == eval::MatchKind::kTruePositive},
                         {"distance_m", p.distance_m},
                         {"dbh_error_cm", p.dbh_error_cm},
                         {"height_error_m", p.height_error_m}});
    }
    j["matches"] = matches;
    std::cout << j.dump(2) << "\n";  // NaN is written as null
    return 0;
  }
  std::string out = fmt::format("inventory: {} estimated trees ({}) vs {} truth trees ({})\n", est.size(),
                                a.trees_path, num_truth_rows, a.truth_path);
  if (truth.size() > num_truth_rows) {
    out += fmt::format("  and {} uncounted trees ({})\n", truth.size() - num_truth_rows,
                       fmt::join(a.uncounted_paths, ", "));
  }
  out += fmt::format("  matched within {:.2f} m; truth counted from DBH >= {:.1f} cm", a.options.radius_m,
                     a.options.min_dbh_cm);
  if (a.options.min_visible_fraction > 0)
    out += fmt::format(", visible >= {:.2f}", a.options.min_visible_fraction);
  if (std::isfinite(a.options.max_dbh_difference_cm)) {
    out += fmt::format(", |DBH difference| <= {:.1f} cm", a.options.max_dbh_difference_cm);
  }
  out += "\n\ndetection\n";
  out += fmt::format("  {:<26}{:>10}\n", "truth trees counted", m.num_truth);
  out += fmt::format("  {:<26}{:>10}\n", "true positives", m.true_positives);
  out += fmt::format("  {:<26}{:>10}\n", "false positives", m.false_positives);
  out += fmt::format("  {:<26}{:>10}\n", "missed (false negatives)", m.false_negatives);
  out += fmt::format("  {:<26}{:>10}\n", "ignored estimates", m.ignored_estimates);
  out += fmt::format("  {:<26}{:>10.3f}\n", "recall", m.recall);
  out += fmt::format("  {:<26}{:>10.3f}\n", "precision", m.precision);
  out += fmt::format("  {:<26}{:>10.3f}\n", "F1", m.f1);
  out += fmt::format("  {:<26}{:>10.3f} m{}\n", "position RMSE", m.position_rmse_m,
                     a.geodetic ? " (absolute, WGS84)" : "");
  out += fmt::format("\nDBH ({} pairs)\n", m.num_dbh_pairs);
  out += fmt::format("  {:<26}{:>10.2f} cm\n", "RMSE", m.dbh_rmse_cm);
  out += fmt::format("  {:<26}{:>10.2f} cm\n", "bias (estimate - truth)", m.dbh_bias_cm);
  out += fmt::format("  {:<26}{:>10.2f} cm\n", "mean absolute deviation", m.dbh_mad_cm);
  out += fmt::format("  {:<26}{:>10.2f} %\n", "mean relative accuracy", m.dbh_relative_accuracy_pct);
  out += fmt::format("\nheight ({} pairs)\n", m.num_height_pairs);
  out += fmt::format("  {:<26}{:>10.2f} m\n", "RMSE", m.height_rmse_m);
  out += fmt::format("  {:<26}{:>10.2f} m\n", "bias (estimate - truth)", m.height_bias_m);
  if (!missed.empty()) out += "\nmissed truth trees: " + IdList(missed) + "\n";
  if (!false_pos.empty())
    out += (missed.empty() ? "\n" : "") + std::string("false positives: ") + IdList(false_pos) + "\n";
  std::cout << out;
  return 0;
}

nlohmann::json StatsJson(const eval::ErrorStats& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.stddev},  {"min", s.min},   {"max", s.max}};
}

std::string StatsRow(const std::string& name, const eval::ErrorStats& s, int decimals) {
  return fmt::format("  {:<22}{:>10.{}f}{:>10.{}f}{:>10.{}f}{:>10.{}f}{:>10.{}f}{:>10.{}f}\n", name, s.rmse,
                     decimals, s.mean, decimals, s.median, decimals, s.stddev, decimals, s.min, decimals,
                     s.max, decimals);
}

int RunTrajectory(TrajectoryArgs a) {
  a.options.max_time_gap_ns = static_cast<int64_t>(std::llround(a.max_time_gap_s * 1e9));
  a.options.align = !a.no_align;
  const auto est = pipeline::ReadTimedPoses(a.estimate_path);
  const auto truth = pipeline::ReadTimedPoses(a.truth_path);
  const eval::TrajectoryMetrics m = eval::EvaluateTrajectory(est, truth, a.options);
  const Eigen::Vector3d t = m.alignment.truth_from_estimate.translation();
  const double rot_deg = Eigen::AngleAxisd(m.alignment.truth_from_estimate.linear()).angle() * 180 / M_PI;
  if (a.json) {
    nlohmann::json j;
    j["estimate"] = a.estimate_path;
    j["truth"] = a.truth_path;
    j["estimate_poses"] = m.num_estimate_poses;
    j["truth_poses"] = m.num_truth_poses;
    j["associated_poses"] = m.num_associated;
    j["alignment"] = {{"type", !a.options.align        ? "none"
                               : a.options.align_scale ? "sim3"
                                                       : "se3"},
                      {"translation_m", {t.x(), t.y(), t.z()}},
                      {"rotation_deg", rot_deg},
                      {"scale", m.alignment.scale}};
    j["ate_translation_m"] = StatsJson(m.ate_translation_m);
    j["ate_rotation_deg"] = StatsJson(m.ate_rotation_deg);
    j["path_length_m"] = m.path_length_m;
    j["rpe"] = {{"segment_m", a.options.rpe_segment_m},
                {"segments", m.rpe_segments},
                {"translation_pct", m.rpe_translation_pct},
                {"rotation_deg_per_100m", m.rpe_rotation_deg_per_100m},
                {"translation_m", StatsJson(m.rpe_translation_m)}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::string out =
      fmt::format("trajectory: {} estimate poses ({}) vs {} truth poses ({}), {} associated\n",
                  m.num_estimate_poses, a.estimate_path, m.num_truth_poses, a.truth_path, m.num_associated);
  if (a.options.align) {
    out += fmt::format(
        "  aligned ({}): translation ({:.3f}, {:.3f}, {:.3f}) m, rotation {:.3f} deg, scale {:.5f}\n",
        a.options.align_scale ? "Sim(3)" : "SE(3)", t.x(), t.y(), t.z(), rot_deg, m.alignment.scale);
  } else {
    out += "  not aligned\n";
  }
  out += fmt::format("\n  {:<22}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}\n", "ATE", "rmse", "mean", "median",
                     "std", "min", "max");
  out += StatsRow("translation (m)", m.ate_translation_m, 4);
  out += StatsRow("rotation (deg)", m.ate_rotation_deg, 3);
  out += fmt::format("\n  path length {:.1f} m\n", m.path_length_m);
  if (m.rpe_segments == 0) {
    out += fmt::format("  RPE: no stretch of {:.1f} m in the truth path\n", a.options.rpe_segment_m);
  } else {
    out += fmt::format(
        "  RPE over {:.1f} m ({} stretches): translation {:.3f} %, rotation {:.3f} deg/100 m, "
        "rmse {:.4f} m\n",
        a.options.rpe_segment_m, m.rpe_segments, m.rpe_translation_pct, m.rpe_rotation_deg_per_100m,
        m.rpe_translation_m.rmse);
  }
  std::cout << out;
  return 0;
}

}  // namespace

void AddEvaluateCommand(CLI::App* app, int* exit_code) {
  CLI::App* cmd =
      app->add_subcommand("evaluate", "Compare outputs with ground truth (inventory, trajectory, segmentation)");
  cmd->require_subcommand(1);

  auto inv = std::make_shared<InventoryArgs>();
  CLI::App* i = cmd->add_subcommand(
      "inventory",
      "Match trees to truth trees by position (optimal, within a radius): detection recall, "
      "precision and F1; DBH RMSE, bias, mean absolute deviation, mean relative accuracy; height");
  i->add_option("--trees", inv->trees_path, "trees.csv from the report stage")->required();
  i->add_option("--truth", inv->truth_path, "Truth trees.csv (e.g. from `simulate`)")->required();
  i->add_option("--uncounted", inv->uncounted_paths,
                "Trees in the plot that are not inventory trees, in the truth's columns (e.g. the simulator's "
                "saplings.csv; repeatable): an estimate on one is ignored, neither a hit nor a false positive");
  i->add_option("--radius-m", inv->options.radius_m, "Largest distance of a matched pair (m)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  i->add_option("--min-dbh-cm", inv->options.min_dbh_cm, "Truth trees thinner than this are not counted (cm)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  i->add_option("--min-visible", inv->options.min_visible_fraction,
                "Truth trees whose visible_fraction is below this are not counted (0..1)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  i->add_option("--max-dbh-diff-cm", inv->options.max_dbh_difference_cm,
                "Also require |DBH difference| <= this for a match (cm; default: position only)")
      ->check(CLI::PositiveNumber);
  i->add_flag("--ok-only", inv->options.dbh_from_ok_only, "DBH errors only from trees with quality ok");
  i->add_option("--matches", inv->matches_path, "Write the per-tree match list to this CSV");
  i->add_option("--estimate-trajectory", inv->estimate_trajectory_path,
                "The run's odometry/trajectory.tum: with --truth-trajectory, trees are moved into the truth "
                "frame by the trajectories' SE(3) alignment");
  i->add_option("--truth-trajectory", inv->truth_trajectory_path, "The true trajectory (TUM), e.g. from `simulate`");
  i->add_flag("--geodetic", inv->geodetic,
              "Match by latitude_deg/longitude_deg (a survey georeferenced from GNSS) instead of x_m, y_m: "
              "position RMSE is then the absolute error; widen --radius-m to the GNSS error");
  i->add_flag("--json", inv->json, "Print JSON instead of text");
  i->callback([inv, exit_code] { *exit_code = RunInventory(*inv); });

  auto traj = std::make_shared<TrajectoryArgs>();
  CLI::App* t = cmd->add_subcommand(
      "trajectory",
      "ATE (Umeyama-aligned, like evo) and RPE per metre travelled of a TUM trajectory against "
      "the truth");
  t->add_option("--estimate", traj->estimate_path, "Estimated trajectory (TUM)")->required();
  t->add_option("--truth", traj->truth_path, "Truth trajectory (TUM), interpolated at the estimate's stamps")
      ->required();
  t->add_option("--rpe-segment-m", traj->options.rpe_segment_m, "Path length of one RPE stretch (m)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  t->add_option("--max-gap-s", traj->max_time_gap_s, "Largest truth gap to interpolate across (s)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  t->add_flag("--scale", traj->options.align_scale, "Align with scale (Sim(3)) instead of SE(3)");
  t->add_flag("--no-align", traj->no_align, "Compare in the given frames, no alignment");
  t->add_flag("--json", traj->json, "Print JSON instead of text");
  t->callback([traj, exit_code] { *exit_code = RunTrajectory(*traj); });

  AddEvaluateSegmentationCommand(cmd, exit_code);
}

}  // namespace forestinv::app
