#include <iostream>

#include "commands.hpp"
#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/config/sim_config.hpp"
#include "forestinv/core/logging.hpp"
#include "forestinv/pipeline/simulate.hpp"

namespace forestinv::app {
namespace {

struct SimulateOptions {
  std::string preset;
  std::string out_dir;
  std::vector<std::string> overrides;
  std::string format = "bag";
  int64_t seed = -1;
  int threads = -1;
  bool overwrite = false;
  bool print_config = false;
};

int RunSimulate(const SimulateOptions& o) {
  std::vector<std::string> overrides = o.overrides;
  if (o.seed >= 0) overrides.push_back("run.seed=" + std::to_string(o.seed));
  if (o.threads >= 0) overrides.push_back("run.threads=" + std::to_string(o.threads));
  const std::string preset = o.preset.empty() ? std::string() : pipeline::FindSimPreset(o.preset);
  const auto config = config::ResolveSections<config::SimConfig>(preset, overrides);
  if (o.print_config) {
    std::cout << config::SectionsToJson(config).dump(2) << "\n";
    return 0;
  }
  if (o.out_dir.empty()) throw Error("simulate: --out DIR is required");
  const pipeline::SurveyFormat format = pipeline::ParseSurveyFormat(o.format);
  const pipeline::SimulateResult r = pipeline::Simulate(config, o.out_dir, o.overwrite, format);
  spdlog::info("simulate: {} frames, {} points, {} IMU samples, {} trees in {:.1f} s ({:.2f} M rays/s) → {}/{}",
               r.frames, r.points, r.imu_samples, r.trees, r.elapsed_s, r.RaysPerSecond() / 1e6, o.out_dir,
               pipeline::SurveyLogName(format));
  return 0;
}

std::string SimKeysHelp() {
  std::string out = "Config keys (--set KEY=VALUE; values via --print-config):\n";
  for (const auto& [key, help] : config::SectionsKeyHelp<config::SimConfig>()) {
    out += "  " + key + std::string(key.size() < 34 ? 34 - key.size() : 1, ' ') + help + "\n";
  }
  return out;
}

}  // namespace

void AddSimulateCommand(CLI::App* app, int* exit_code) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app->add_subcommand(
      "simulate", "Simulate a forest survey (LiDAR + IMU bag) with complete ground truth");
  cmd->add_option("-p,--preset", o->preset,
                  "Scenario: a name from configs/sim/ (e.g. paper-birch-25m) or a JSON file");
  cmd->add_option("-o,--out", o->out_dir, "Output folder (survey.bag, trees.csv, trajectory.tum, ...)");
  cmd->add_option("--format", o->format,
                  "Survey log: bag (ROS 1, survey.bag), mcap or db3 (ROS 2 bag folder survey/)")
      ->check(CLI::IsMember({"bag", "mcap", "db3"}));
  cmd->add_option("-s,--set", o->overrides, "Override one key: section.key=value (repeatable)")
      ->type_name("KEY=VALUE");
  cmd->add_option("--seed", o->seed, "Seed (same as --set run.seed=N)")->check(CLI::NonNegativeNumber);
  cmd->add_option("-j,--threads", o->threads, "Worker threads (0 = all cores); output does not depend on it")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--overwrite", o->overwrite, "Replace the output folder if it exists");
  cmd->add_flag("--print-config", o->print_config, "Print the resolved configuration and exit");
  cmd->footer(SimKeysHelp());
  cmd->callback([o, exit_code] { *exit_code = RunSimulate(*o); });
}

}  // namespace forestinv::app
