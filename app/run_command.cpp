// `curesim run SCENARIO [-o OUT] [--set K=V ...] [--seed N] [--quiet]` and `curesim check`.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "curesim/config/load.hpp"
#include "curesim/io/run_file.hpp"
#include "curesim/runner/run_scenario.hpp"
#include "provenance.hpp"

namespace curesim::app {
namespace {

std::atomic<bool> g_stop_requested{false};
extern "C" void OnTerminate(int) { g_stop_requested.store(true); }

std::vector<config::Override> ToOverrides(const std::vector<std::string>& sets) {
  std::vector<config::Override> out;
  for (const auto& s : sets) out.push_back({s});
  return out;
}

struct RunOptions {
  std::string scenario_path;
  std::string output_path;
  std::vector<std::string> sets;
  std::optional<std::int64_t> seed;
  bool quiet = false;
};

int Run(const RunOptions& options) {
  auto overrides = ToOverrides(options.sets);
  if (options.seed) overrides.push_back({"seed=" + std::to_string(*options.seed)});
  const config::Scenario scenario = config::LoadScenarioFile(options.scenario_path, overrides);
  const std::string path =
      options.output_path.empty() ? config::ResolvedOutputPath(scenario) : options.output_path;

  std::signal(SIGTERM, OnTerminate);
  std::signal(SIGINT, OnTerminate);
  io::Provenance origin;
  origin.command_line = CommandLine();
  origin.created = UtcNowIso8601();
  origin.host = HostName();
  const runner::ScenarioRun run = runner::RunAndWrite(scenario, path, origin, &g_stop_requested);
  if (run.outcome.reason == loop::EndReason::kStopped) {
    std::cerr << "curesim: " << options.scenario_path
              << ": run stopped by a signal at t = " << run.history.time.back()
              << " s; no output written\n";
    return kExitRunFailed;
  }

  if (!options.quiet) {
    std::printf("%s: %s, %lld control steps, status: %s\n", path.c_str(),
                loop::ToString(run.outcome.reason).c_str(),
                static_cast<long long>(run.outcome.control_steps), run.Status().c_str());
    for (const auto& [name, value] : run.metrics.Named())
      std::printf("  %-30s %.6g\n", name.c_str(), value);
  }
  if (run.Failed()) {
    std::cerr << "curesim: " << options.scenario_path << ": run " << run.Status() << " (" << path
              << " holds the failed run)\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace

Command AddRunCommand(CLI::App& app) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* run = app.add_subcommand("run", "run one scenario and write its HDF5 file");
  run->add_option("scenario", options->scenario_path, "scenario YAML file")->required();
  run->add_option("-o,--output", options->output_path, "output HDF5 file (default output.path)");
  run->add_option("--set", options->sets, "override KEY=VALUE (dotted key; repeatable)");
  run->add_option("--seed", options->seed, "camera-noise seed (overrides the scenario's)");
  run->add_flag("-q,--quiet", options->quiet, "print nothing on success");
  return {run, [options] { return Run(*options); }};
}

Command AddCheckCommand(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  CLI::App* check = app.add_subcommand("check", "validate a scenario and print it resolved");
  check->add_option("scenario", *path, "scenario YAML file")->required();
  check->add_option("--set", *sets, "override KEY=VALUE (dotted key; repeatable)");
  return {
      check, [path, sets] {
        std::cout << config::ScenarioToYaml(config::LoadScenarioFile(*path, ToOverrides(*sets)));
        return kExitOk;
      }};
}

}  // namespace curesim::app
