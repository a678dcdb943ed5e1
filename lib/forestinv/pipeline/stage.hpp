#pragma once
// The Stage interface (ARCHITECTURE.md §3): a stage declares its name, inputs,
// outputs, the config slice it depends on and a version, and runs by reading
// the work directory and writing into a temporary output folder that the
// runner renames into place on success.
#include <nlohmann/json.hpp>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "forestinv/config/config.hpp"

namespace forestinv::pipeline {

// Stands for the survey log (or input map) in Stage::Inputs().
inline constexpr const char* kLogInput = "@log";

// What the pipeline was given: a survey log (ROS bag, scan folder) or a
// point-cloud map (LAS/PCD/PLY from a TLS scanner or another SLAM system).
// Map input skips odometry: the map is the segment stage's input.
enum class InputKind { kSurveyLog, kMap };
// By the path's extension (io::IsPointCloudFile); does not open the file.
InputKind InputKindOf(const std::string& log_path);
const char* InputKindName(InputKind kind);  // "survey log" / "point-cloud map"

struct StageContext {
  const config::Config* config = nullptr;
  std::string work_dir;  // read inputs here: work_dir/<input>
  std::string out_dir;   // write outputs here: out_dir/<output relative to the stage folder>
  std::string log_path;  // the survey log (resolved path), for stages that read kLogInput
  InputKind input_kind = InputKind::kSurveyLog;
  int threads = 1;       // resolved from general.threads (0 = all cores)

  std::string InputPath(const std::string& relative) const;   // work_dir/relative
  std::string OutputPath(const std::string& file_name) const;  // out_dir/file_name
};

struct StageResult {
  nlohmann::json metrics = nlohmann::json::object();  // recorded in the manifest
  std::vector<std::string> warnings;
};

class Stage {
 public:
  virtual ~Stage() = default;
  virtual std::string_view Name() const = 0;         // CLI subcommand and folder name
  virtual std::string_view Description() const = 0;  // its --help line
  // Paths relative to the work dir ("odometry/trajectory.tum"), or kLogInput,
  // for this kind of pipeline input.
  virtual std::vector<std::string> Inputs(InputKind kind) const = 0;
  // False when the stage has nothing to do for this kind of input (odometry
  // on a map); the runner then skips it and says why.
  virtual bool AppliesTo(InputKind kind) const {
    (void)kind;
    return true;
  }
  // Paths relative to the work dir, all inside the stage's own folder
  // ("fit-dbh/trees.csv").
  virtual std::vector<std::string> Outputs() const = 0;
  // The config slice the outputs depend on; its hash decides staleness. Thread
  // counts never belong here (results do not depend on them).
  virtual nlohmann::json Params(const config::Config& config) const = 0;
  virtual int Version() const = 0;  // bump when the output changes meaning
  virtual StageResult Run(const StageContext& context) const = 0;
};

using StageList = std::vector<std::unique_ptr<Stage>>;

}  // namespace forestinv::pipeline
