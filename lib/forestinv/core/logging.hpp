#pragma once
// Logging through spdlog: one console sink for the user (stderr) and, while a
// stage runs, a file sink at <work>/logs/<stage>.log.
#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace forestinv {

// Sets up the console logger. `level` is trace|debug|info|warn|error|off;
// `quiet` shows warnings and errors only. Throws Error on an unknown level.
void InitLogging(const std::string& level, bool quiet);

// The console log level in force (for progress bars: they hide when quiet).
spdlog::level::level_enum ConsoleLevel();

// While alive, log messages also go to `path` (created, appended).
class ScopedFileLog {
 public:
  explicit ScopedFileLog(const std::string& path);
  ~ScopedFileLog();
  ScopedFileLog(const ScopedFileLog&) = delete;
  ScopedFileLog& operator=(const ScopedFileLog&) = delete;

 private:
  std::shared_ptr<spdlog::sinks::sink> sink_;
};

}  // namespace forestinv
