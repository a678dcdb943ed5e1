// scripts/batch.sh (the Snakemake workflow in scripts/batch/) on two small
// simulated plots with local cores: one forestinv run per survey, merged into
// inventory.csv and plots.csv with plot_id first; a folder of logs and a sheet
// of logs with plot ids and per-plot options. Map inputs (the simulator's
// truth_map.pcd) keep it short; the workflow does not care what the log is.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "e2e/e2e_support.hpp"
#include "support/test_support.hpp"

namespace forestinv {
namespace {

namespace fs = std::filesystem;
using ::forestinv::testing::ReadFile;
using ::forestinv::testing::RunCommand;
using ::forestinv::testing::ScratchDir;
using ::forestinv::testing::WriteFile;
using ::testing::HasSubstr;

using Row = std::vector<std::string>;

// Comma-separated rows with forestinv's quoting ("..." with "" for a quote).
std::vector<Row> ReadCsv(const std::string& path) {
  const std::string text = ReadFile(path);
  std::vector<Row> rows;
  Row row;
  std::string field;
  bool quoted = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted && c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
      field += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (!quoted && (c == ',' || c == '\n')) {
      row.push_back(field);
      field.clear();
      if (c == '\n') {
        rows.push_back(row);
        row.clear();
      }
    } else {
      field += c;
    }
  }
  return rows;
}

std::string BatchCommand(const std::string& source, const std::string& out, const std::string& extra) {
  return "FORESTINV=" + e2e::Quote(FORESTINV_BINARY) + " " + e2e::Quote(FORESTINV_SOURCE_DIR "/scripts/batch.sh") +
         " " + e2e::Quote(source) + " " + e2e::Quote(out) + " --cores 2 " + extra;
}

// inventory.csv holds exactly each plot's trees.csv rows behind its plot id,
// plots.csv each plot's summary row; returns the plot ids in inventory order.
std::vector<std::string> CheckMerged(const std::string& out, const std::set<std::string>& expected_plots) {
  const auto inventory = ReadCsv(out + "/inventory.csv");
  const auto plots = ReadCsv(out + "/plots.csv");
  EXPECT_FALSE(inventory.empty());
  EXPECT_EQ(plots.size(), expected_plots.size() + 1);
  if (inventory.empty() || plots.empty()) return {};
  EXPECT_EQ(inventory[0][0], "plot_id");
  EXPECT_EQ(plots[0][0], "plot_id");
  size_t expected_rows = 0;
  std::vector<std::string> order;
  for (const std::string& plot : expected_plots) {
    const auto trees = ReadCsv(out + "/plots/" + plot + "/report/trees.csv");
    const auto summary = ReadCsv(out + "/plots/" + plot + "/report/plot_summary.csv");
    EXPECT_GE(trees.size(), 4u) << plot << ": expected a few trees";
    Row header = {"plot_id"};
    header.insert(header.end(), trees[0].begin(), trees[0].end());
    EXPECT_EQ(inventory[0], header);
    std::vector<Row> mine;
    for (size_t i = 1; i < inventory.size(); ++i) {
      if (inventory[i][0] == plot) mine.emplace_back(inventory[i].begin() + 1, inventory[i].end());
    }
    EXPECT_EQ(mine, std::vector<Row>(trees.begin() + 1, trees.end())) << plot;
    expected_rows += trees.size() - 1;
    bool found = false;
    for (size_t i = 1; i < plots.size(); ++i) {
      if (plots[i][0] != plot) continue;
      found = true;
      EXPECT_EQ(Row(plots[i].begin() + 1, plots[i].end()), summary.at(1)) << plot;
    }
    EXPECT_TRUE(found) << plot << " missing from plots.csv";
  }
  EXPECT_EQ(inventory.size() - 1, expected_rows);
  for (size_t i = 1; i < inventory.size(); ++i) {
    EXPECT_EQ(expected_plots.count(inventory[i][0]), 1u) << "unknown plot id " << inventory[i][0];
    if (order.empty() || order.back() != inventory[i][0]) order.push_back(inventory[i][0]);
  }
  return order;
}

TEST(BatchWorkflowTest, FolderAndSheetOfSurveysMergeIntoOneInventory) {
  if (RunCommand("command -v snakemake").exit_code != 0) {
    GTEST_SKIP() << "snakemake is not installed (apt-get install snakemake): batch workflow test skipped";
  }
  ScratchDir dir;
  ASSERT_EQ(e2e::SimulateTinySurvey(dir / "sim-a", 21, 3.0), "");
  ASSERT_EQ(e2e::SimulateTinySurvey(dir / "sim-b", 22, 3.0), "");
  const std::string boundary = "--set report.boundary_xy_m=[-5,-5,5,-5,5,5,-5,5]";

  // A folder: every log in it is a plot named after its file; other files are ignored.
  const std::string logs = dir / "logs";
  fs::create_directories(logs);
  fs::create_symlink(dir / "sim-a/truth_map.pcd", logs + "/plot-a.pcd");
  fs::create_symlink(dir / "sim-b/truth_map.pcd", logs + "/plot-b.pcd");
  WriteFile(logs + "/field-notes.txt", "not a survey\n");
  const std::string out = dir / "out";
  auto r = RunCommand(BatchCommand(logs, out, "--config threads=1 'run_args=" + boundary + "'"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(CheckMerged(out, {"plot-a", "plot-b"}), (std::vector<std::string>{"plot-a", "plot-b"}));
  EXPECT_THAT(ReadFile(out + "/logs/plot-a.log"), HasSubstr("report: plots/plot-a/report/report.html"));
  r = RunCommand(BatchCommand(logs, out, "--config threads=1 'run_args=" + boundary + "'"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Nothing to be done"));

  // A sheet: plot ids of one's own, relative paths, options per plot.
  WriteFile(dir / "plots.csv", "plot_id,log,args\n# comments and blank lines are skipped\n\n"
                               "north-07,sim-a/truth_map.pcd,\"" + boundary + "\"\n"
                               "south-12," + (dir / "sim-b/truth_map.pcd") + ",\"" + boundary +
                               " --set cluster.min_cluster_points=35\"\n");
  const std::string out2 = dir / "out2";
  r = RunCommand(BatchCommand(dir / "plots.csv", out2, "--config threads=1"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(CheckMerged(out2, {"north-07", "south-12"}), (std::vector<std::string>{"north-07", "south-12"}));
  EXPECT_THAT(ReadFile(out2 + "/plots/south-12/config.resolved.json"), HasSubstr("\"min_cluster_points\": 35"));

  // A bad sheet fails before any job, naming the problem.
  WriteFile(dir / "bad.csv", "plot_id,log\nnorth 07," + (dir / "sim-a/truth_map.pcd") + "\n");
  r = RunCommand(BatchCommand(dir / "bad.csv", dir / "out3", ""));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("plot id 'north 07'"));
  EXPECT_FALSE(fs::exists(dir / "out3/plots"));
}

}  // namespace
}  // namespace forestinv
