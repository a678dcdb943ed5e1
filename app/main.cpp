// forestinv: LiDAR forest survey → map → per-tree inventory.
// CLI wiring only; every subcommand calls a typed library function.
#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.hpp"
#include "forestinv/core/error.hpp"
#include "forestinv/core/logging.hpp"
#include "huge_pages.hpp"
#include "stop_signals.hpp"

namespace {

constexpr int kExitError = 1;

}  // namespace

int main(int argc, char** argv) {
  forestinv::app::ReexecWithHugePages(argc, argv);
  // Before any other thread starts, so that every thread inherits the mask.
  forestinv::app::InstallStopSignalWatcher();
  CLI::App app{
      "forestinv — turns a recorded forest survey (LiDAR + IMU log) into a map and a per-tree "
      "inventory.\nRun `forestinv <command> --help` for a command's options."};
  app.set_version_flag("--version", std::string("forestinv ") + FORESTINV_VERSION);
  app.require_subcommand(1);
  std::string log_level = "info";
  bool quiet = false;
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();
  app.add_flag("-q,--quiet", quiet, "Only warnings and errors; no progress bars");
  app.parse_complete_callback([&] {
    try {
      forestinv::InitLogging(log_level, quiet);
    } catch (const forestinv::Error& e) {
      throw CLI::ValidationError(e.what());
    }
  });

  int exit_code = 0;
  forestinv::app::AddInfoCommand(&app, &exit_code);
  forestinv::app::AddPipelineCommands(&app, &exit_code);
  forestinv::app::AddSimulateCommand(&app, &exit_code);
  forestinv::app::AddEvaluateCommand(&app, &exit_code);
  std::string command_line = "forestinv";
  for (int i = 1; i < argc; ++i) command_line += std::string(" ") + argv[i];
  forestinv::app::AddTrainSegCommand(&app, &exit_code, command_line);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const forestinv::Error& e) {
    std::cerr << "forestinv: error: " << e.what() << "\n";
    return kExitError;
  } catch (const std::exception& e) {
    std::cerr << "forestinv: internal error: " << e.what() << "\n";
    return kExitError;
  }
  return exit_code;
}
