#include "forestinv/core/logging.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <algorithm>

#include "forestinv/core/error.hpp"

namespace forestinv {
namespace {

spdlog::level::level_enum g_console_level = spdlog::level::info;

std::shared_ptr<spdlog::logger> MainLogger() {
  auto logger = spdlog::default_logger();
  return logger;
}

}  // namespace

void InitLogging(const std::string& level, bool quiet) {
  const auto parsed = spdlog::level::from_str(level);
  // from_str maps unknown strings to "off"; only accept that when asked for.
  if (parsed == spdlog::level::off && level != "off") {
    throw Error("--log-level " + level + ": expected trace, debug, info, warn, error or off");
  }
  g_console_level = quiet ? std::max(parsed, spdlog::level::warn) : parsed;
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  console->set_level(g_console_level);
  console->set_pattern("%^[%l]%$ %v");
  auto logger = std::make_shared<spdlog::logger>("forestinv", console);
  logger->set_level(spdlog::level::trace);
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);
}

spdlog::level::level_enum ConsoleLevel() { return g_console_level; }

ScopedFileLog::ScopedFileLog(const std::string& path) {
  try {
    sink_ = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, /*truncate=*/false);
  } catch (const spdlog::spdlog_ex& e) {
    throw Error(path + ": cannot open log file (" + e.what() + ")");
  }
  sink_->set_level(spdlog::level::debug);
  sink_->set_pattern("%Y-%m-%dT%H:%M:%S.%e [%l] %v");
  MainLogger()->sinks().push_back(sink_);
}

ScopedFileLog::~ScopedFileLog() {
  auto& sinks = MainLogger()->sinks();
  sink_->flush();
  sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
}

}  // namespace forestinv
