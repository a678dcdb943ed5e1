#include "forestinv/pipeline/stage.hpp"

#include <filesystem>

#include "forestinv/io/cloud_file.hpp"

namespace forestinv::pipeline {

InputKind InputKindOf(const std::string& log_path) {
  return io::IsPointCloudFile(log_path) ? InputKind::kMap : InputKind::kSurveyLog;
}

const char* InputKindName(InputKind kind) {
  return kind == InputKind::kMap ? "point-cloud map" : "survey log";
}

std::string StageContext::InputPath(const std::string& relative) const {
  if (relative == kLogInput) return log_path;
  return (std::filesystem::path(work_dir) / relative).string();
}

std::string StageContext::OutputPath(const std::string& file_name) const {
  return (std::filesystem::path(out_dir) / file_name).string();
}

}  // namespace forestinv::pipeline
