#pragma once
// Each subcommand: Add* wires its options into CLI11; the callback calls the
// library and returns an exit code through the `exit_code` out-parameter.
#include <CLI/CLI.hpp>
#include <string>

namespace forestinv::app {

void AddInfoCommand(CLI::App* app, int* exit_code);
void AddSimulateCommand(CLI::App* app, int* exit_code);
void AddEvaluateCommand(CLI::App* app, int* exit_code);
// `evaluate segmentation`, under the `evaluate` command.
void AddEvaluateSegmentationCommand(CLI::App* evaluate, int* exit_code);
// command_line: recorded in the trained model, so it says how it was made.
void AddTrainSegCommand(CLI::App* app, int* exit_code, const std::string& command_line);
// `run` and one subcommand per registered stage; nothing when no stage exists.
void AddPipelineCommands(CLI::App* app, int* exit_code);

}  // namespace forestinv::app
