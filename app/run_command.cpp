// `curesim run SCENARIO [-o OUT] [--set K=V ...] [--seed N] [--quiet]` and `curesim check`.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include "commands.hpp"
#include "curesim/common/temporary_files.hpp"
#include "curesim/config/load.hpp"
#include "curesim/io/output_target.hpp"
#include "curesim/io/run_file.hpp"
#include "curesim/runner/run_scenario.hpp"
#include "integer_option.hpp"
#include "provenance.hpp"

namespace curesim::app {
namespace {

constexpr std::int64_t kMaxSeed = std::numeric_limits<std::int64_t>::max();

std::atomic<bool> g_stop_requested{false};
extern "C" void OnTerminate(int) { g_stop_requested.store(true); }

std::vector<config::Override> ToOverrides(const std::vector<std::string>& sets) {
  std::vector<config::Override> out;
  for (const auto& s : sets) out.push_back({s});
  return out;
}

struct RunOptions {
  std::string scenario_path;
  std::optional<std::string> output_path;  // `-o ""` is an error, not "use the default"
  std::vector<std::string> sets;
  std::optional<std::string> seed;  // decimal, checked by DecimalInteger
  bool quiet = false;
};

int Run(const RunOptions& options) {
  auto overrides = ToOverrides(options.sets);
  if (options.seed) {
    overrides.push_back({"seed=" + std::to_string(*ParseDecimal(*options.seed, 0, kMaxSeed))});
  }
  const config::Scenario scenario = config::LoadScenarioFile(options.scenario_path, overrides);
  // Before the run: a target that cannot be written is bad input, not a failure after it.
  const std::string path = io::CheckedRunOutputPath(
      scenario, options.scenario_path, options.output_path ? &*options.output_path : nullptr);
  common::RemoveStaleTemporaryFiles(std::filesystem::path(path).parent_path().string());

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
  run->add_option("--seed", options->seed, "camera-noise seed (overrides the scenario's)")
      ->check(DecimalInteger(0, kMaxSeed));
  run->add_flag("-q,--quiet", options->quiet, "print nothing on success");
  return {run, [options] { return Run(*options); }};
}

Command AddCheckCommand(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  CLI::App* check = app.add_subcommand("check", "validate a scenario and print it resolved");
  check->add_option("scenario", *path, "scenario YAML file")->required();
  check->add_option("--set", *sets, "override KEY=VALUE (dotted key; repeatable)");
  return {check, [path, sets] {
            const config::Scenario scenario = config::LoadScenarioFile(*path, ToOverrides(*sets));
            std::cout << config::ScenarioToYaml(scenario);
            // As YAML comments, so that the output stays a loadable scenario.
            const std::vector<config::ModelError> errors = config::ModelErrors(scenario);
            if (errors.empty()) std::cout << "# model: equal to the truth (material, source)\n";
            for (const config::ModelError& e : errors) {
              std::cout << "# model error: " << e.key << " = " << e.model << " (truth " << e.truth
                        << ")\n";
            }
            return kExitOk;
          }};
}

}  // namespace curesim::app
