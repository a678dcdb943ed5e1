#include <iostream>

#include "commands.hpp"
#include "forestinv/config/sectioned_config.hpp"
#include "forestinv/config/train_seg_options.hpp"
#include "forestinv/core/logging.hpp"
#include "forestinv/pipeline/train_seg.hpp"

namespace forestinv::app {
namespace {

struct TrainSegArgs {
  std::vector<std::string> sources;
  std::string model;
  std::string config_file;
  std::vector<std::string> overrides;
  std::string kitti_classes;
  int64_t seed = -1;
  int epochs = -1;
  int threads = -1;
  bool resume = false;
  bool print_config = false;
  std::string command;
};

int RunTrainSeg(const TrainSegArgs& a) {
  std::vector<std::string> overrides = a.overrides;
  if (a.seed >= 0) overrides.push_back("train.seed=" + std::to_string(a.seed));
  if (a.epochs >= 0) overrides.push_back("train.epochs=" + std::to_string(a.epochs));
  if (a.threads >= 0) overrides.push_back("train.threads=" + std::to_string(a.threads));
  const auto config = config::ResolveSections<config::TrainSegConfig>(a.config_file, overrides);
  if (a.print_config) {
    std::cout << config::SectionsToJson(config).dump(2) << "\n";
    return 0;
  }
  if (a.sources.empty()) throw Error("train-seg: give at least one labelled source (a simulated survey folder)");
  if (a.model.empty()) throw Error("train-seg: --out MODEL is required");
  pipeline::TrainSegJob job;
  job.sources = a.sources;
  job.model_path = a.model;
  job.resume = a.resume;
  job.options = config.train;
  job.input = config.input;
  job.kitti_class_map = a.kitti_classes;
  job.command = a.command;
  const pipeline::TrainSegOutcome r = pipeline::TrainSegmentation(job);
  spdlog::info("train-seg: {} training / {} validation images, best epoch {} (validation mIoU {:.3f}) in {:.0f} s → {}",
               r.train_images, r.val_images, r.best_epoch, r.best_val_miou, r.seconds, a.model);
  return 0;
}

std::string TrainKeysHelp() {
  std::string out = "Config keys (--set KEY=VALUE; values via --print-config):\n";
  for (const auto& [key, help] : config::SectionsKeyHelp<config::TrainSegConfig>()) {
    if (key.rfind("train.", 0) != 0 && key != "input.lidar_topic" && key != "input.min_range_m") continue;
    out += "  " + key + std::string(key.size() < 28 ? 28 - key.size() : 1, ' ') + help + "\n";
  }
  return out;
}

}  // namespace

void AddTrainSegCommand(CLI::App* app, int* exit_code, const std::string& command_line) {
  auto a = std::make_shared<TrainSegArgs>();
  a->command = command_line;
  CLI::App* cmd = app->add_subcommand(
      "train-seg",
      "Train the range-image segmentation network on labelled scans (simulated surveys, SemanticKITTI, PCD/LAS/PLY)");
  cmd->add_option("DATA", a->sources,
                  "Labelled sources: `forestinv simulate` folders (survey log + truth_labels.bag), SemanticKITTI "
                  "sequences (velodyne/ + labels/), or folders of scans as .pcd/.las/.ply files (sensor frame, "
                  "name order) labelled by a `label` field (1 ground, 2 trunk, 3 foliage, 4 other) or a LAS "
                  "classification (2 ground, 3-5 vegetation, 64 trunk)");
  cmd->add_option("-o,--out", a->model, "Model file to write (e.g. models/mid360.pt)");
  cmd->add_flag("--resume", a->resume, "Continue an interrupted training from MODEL.ckpt");
  cmd->add_option("-c,--config", a->config_file, "JSON file with \"train\" and \"input\" sections")
      ->check(CLI::ExistingFile);
  cmd->add_option("-s,--set", a->overrides, "Override one key: train.key=value (repeatable)")->type_name("KEY=VALUE");
  cmd->add_option("--kitti-classes", a->kitti_classes,
                  "SemanticKITTI label ids to classes, over the default map: \"id:class,...\" "
                  "(class: unlabelled, ground, trunk, foliage, other)");
  cmd->add_option("--epochs", a->epochs, "Epochs (same as --set train.epochs=N)")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", a->seed, "Seed (same as --set train.seed=N)")->check(CLI::NonNegativeNumber);
  cmd->add_option("-j,--threads", a->threads, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--print-config", a->print_config, "Print the resolved configuration and exit");
  cmd->footer(TrainKeysHelp());
  cmd->callback([a, exit_code] { *exit_code = RunTrainSeg(*a); });
}

}  // namespace forestinv::app
