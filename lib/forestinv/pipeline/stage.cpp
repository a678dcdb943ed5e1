#include "forestinv/pipeline/stage.hpp"

#include <filesystem>

namespace forestinv::pipeline {

std::string StageContext::InputPath(const std::string& relative) const {
  if (relative == kLogInput) return log_path;
  return (std::filesystem::path(work_dir) / relative).string();
}

std::string StageContext::OutputPath(const std::string& file_name) const {
  return (std::filesystem::path(out_dir) / file_name).string();
}

}  // namespace forestinv::pipeline
