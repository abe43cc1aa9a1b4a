#pragma once
// The subcommands of `curesim`: each file app/<name>_command.cpp registers one on the CLI11 app
// and returns what runs it. main.cpp parses, dispatches and maps exceptions to exit codes.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace curesim::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;  // also `compare`: the files differ
inline constexpr int kExitBadInput = 2;

struct Command {
  CLI::App* subcommand;
  std::function<int()> run;
};

// The whole command line, for provenance.
const std::string& CommandLine();

Command AddRunCommand(CLI::App& app);
Command AddCheckCommand(CLI::App& app);
Command AddCompareCommand(CLI::App& app);
Command AddSweepCommand(CLI::App& app);
Command AddLayoutCommand(CLI::App& app);

}  // namespace curesim::app
