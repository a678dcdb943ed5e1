#pragma once
// Each subcommand: Add* wires its options into CLI11; the callback calls the
// library and returns an exit code through the `exit_code` out-parameter.
#include <CLI/CLI.hpp>

namespace forestinv::app {

void AddInfoCommand(CLI::App* app, int* exit_code);
void AddSimulateCommand(CLI::App* app, int* exit_code);
void AddEvaluateCommand(CLI::App* app, int* exit_code);
// `run` and one subcommand per registered stage; nothing when no stage exists.
void AddPipelineCommands(CLI::App* app, int* exit_code);

}  // namespace forestinv::app
