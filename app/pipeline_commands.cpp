#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_options.hpp"
#include "commands.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/pipeline/runner.hpp"
#include "forestinv/pipeline/stages/georeference_file.hpp"
#include "forestinv/pipeline/stages.hpp"
#include "stop_signals.hpp"

namespace forestinv::app {
namespace {

struct PipelineOptions {
  CommonOptions common;
  std::string log_path;
  std::string from, to;
  bool force = false;
  bool dry_run = false;
};

// Where the map sits on the Earth, when the log had GNSS fixes (odometry/georeference.json).
void PrintGeoreference(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return;
  pipeline::MapGeoreference g;
  try {
    g = pipeline::ReadGeoreferenceFile(path.string());
  } catch (const Error&) {
    return;  // the report stage reads it too, and says what is wrong with it
  }
  if (g.fixes == 0) return;  // no GNSS in the log: nothing to say
  if (!g.georeferenced) {
    std::cout << fmt::format("not georeferenced: {}\n", g.reason);
    return;
  }
  const Geodetic start = g.GeodeticOf(Eigen::Vector3d::Zero());  // the map frame's origin
  const double lat = start.latitude_deg, lon = start.longitude_deg;
  std::cout << fmt::format("georeferenced (GNSS, {} fixes, residual RMS {:.2f} m): map origin {:.6f} {} {:.6f} {}; "
                           "trees.csv has latitude/longitude\n",
                           g.observations, g.residual_rms_horizontal_m, std::abs(lat), lat >= 0 ? "N" : "S",
                           std::abs(lon), lon >= 0 ? "E" : "W");
}

// The plot's headline figures and where the report is, once there is one.
void PrintHeadline(const std::string& work_dir) {
  const std::filesystem::path report = std::filesystem::path(work_dir) / "report";
  std::ifstream in(report / "summary.json");
  if (!in) return;
  nlohmann::json s;
  try {
    in >> s;
  } catch (const nlohmann::json::exception&) {
    return;
  }
  auto number = [&](const char* key, int decimals) {
    const auto it = s.find(key);
    return it != s.end() && it->is_number() ? fmt::format("{:.{}f}", it->get<double>(), decimals) : std::string("-");
  };
  std::cout << fmt::format("report: {}\n", (report / "report.html").string())
            << fmt::format("trees: {}  stems/ha: {}  basal area: {} m2/ha  QMD: {} cm  Lorey's height: {} m  area: {} m2\n",
                           number("n_trees", 0), number("stems_per_ha", 0), number("basal_area_m2_per_ha", 1),
                           number("qmd_cm", 1), number("lorey_height_m", 1), number("area_m2", 0));
  PrintGeoreference(std::filesystem::path(work_dir) / "odometry" / "georeference.json");
}

int RunPipeline(const PipelineOptions& o, const std::string& only_stage) {
  const config::Config config = ResolveCommonConfig(o.common);
  if (o.common.print_config) {
    std::cout << config.ToJson().dump(2) << "\n";
    return 0;
  }
  pipeline::RunRequest request;
  request.work_dir = o.common.work_dir;
  request.log_path = o.log_path;
  request.from = only_stage.empty() ? o.from : only_stage;
  request.to = only_stage.empty() ? o.to : only_stage;
  // Naming one stage means "rerun it", the debugging loop.
  request.force = o.force || !only_stage.empty();
  request.dry_run = o.dry_run;
  pipeline::RunControl control;  // SIGINT/SIGTERM stop the run between commits
  request.control = &control;
  const pipeline::Runner runner(pipeline::Stages(), config);
  pipeline::RunReport report;
  {
    const ScopedStoppableRun stoppable(&control);
    report = runner.Run(request);
  }
  if (o.dry_run) {
    for (const auto& p : report.plan) {
      std::cout << p.name << ": " << (p.will_run ? "would run (" + p.reason + ")" : p.reason) << "\n";
    }
  } else if (report.ran.empty()) {
    std::cerr << "nothing to do: every stage is up to date in " << o.common.work_dir << "\n";
  }
  if (!o.dry_run) PrintHeadline(o.common.work_dir);
  return 0;
}

}  // namespace

void AddPipelineCommands(CLI::App* app, int* exit_code) {
  const auto& stages = pipeline::Stages();
  if (stages.empty()) return;  // no stage works yet: offer no command that would do nothing

  auto run = std::make_shared<PipelineOptions>();
  CLI::App* cmd = app->add_subcommand(
      "run", "Run every stale stage in order on a survey log (skips up-to-date stages)");
  cmd->add_option("LOG", run->log_path,
                  "Survey log (ROS1 bag, scan folder) or point-cloud map; default: the one in the "
                  "work directory's manifest");
  AddCommonOptions(cmd, &run->common, /*work_required=*/true);
  cmd->add_option("--from", run->from, "First stage to consider");
  cmd->add_option("--to", run->to, "Last stage to consider");
  cmd->add_flag("--force", run->force, "Rerun the selected stages even when up to date");
  cmd->add_flag("--dry-run", run->dry_run, "Only say which stages would run and why");
  cmd->footer(ConfigKeysHelp());
  cmd->callback([run, exit_code] { *exit_code = RunPipeline(*run, ""); });

  for (const auto& stage : stages) {
    auto options = std::make_shared<PipelineOptions>();
    const std::string name(stage->Name());
    CLI::App* sub = app->add_subcommand(name, std::string(stage->Description()));
    sub->add_option("LOG", options->log_path, "Survey log; default: the one in the manifest");
    AddCommonOptions(sub, &options->common, /*work_required=*/true);
    sub->footer(ConfigKeysHelp());
    sub->callback([options, exit_code, name] { *exit_code = RunPipeline(*options, name); });
  }
}

}  // namespace forestinv::app
