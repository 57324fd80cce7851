#pragma once
// `cncfnn-sim coupled SCENARIO.yaml`: the coupled force / spindle-power
// experiment (issue 7), five controllers side by side.

#include <CLI/CLI.hpp>
#include <string>

namespace cncfnn::tools {

struct CoupledCommand {
  std::string scenario;
  std::string out_dir = ".";
  std::string markdown;
  bool plots = true;
};

/// Adds the subcommand; the options land in `cmd`.
CLI::App* add_coupled_subcommand(CLI::App& app, CoupledCommand& cmd);
/// Runs it. Exit code: 0 ok, 1 runtime failure, 2 bad scenario.
int run_coupled_command(const CoupledCommand& cmd, const std::string& materials_path);

}  // namespace cncfnn::tools
