// curesim: the command line. Thin: parses arguments with CLI11 and calls the library.
//
// Exit codes: 0 success; 1 the run failed (non-finite state, solver failure, I/O failure);
// 2 bad input (usage, scenario, file not found). CLI11's own codes never leak out.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/io/run_file.hpp"
#include "curesim/sim/run_scenario.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;

std::atomic<bool> g_stop_requested{false};
extern "C" void OnTerminate(int) { g_stop_requested.store(true); }

std::string JoinCommandLine(int argc, char** argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    if (i > 0) out += ' ';
    out += argv[i];
  }
  return out;
}

std::string UtcNowIso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

std::vector<curesim::config::Override> ToOverrides(const std::vector<std::string>& sets) {
  std::vector<curesim::config::Override> out;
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

int Run(const RunOptions& options, const std::string& command_line) {
  auto overrides = ToOverrides(options.sets);
  if (options.seed) overrides.push_back({"seed=" + std::to_string(*options.seed)});
  const curesim::config::Scenario scenario =
      curesim::config::LoadScenarioFile(options.scenario_path, overrides);
  const std::string path = options.output_path.empty()
                               ? curesim::config::ResolvedOutputPath(scenario)
                               : options.output_path;

  std::signal(SIGTERM, OnTerminate);
  std::signal(SIGINT, OnTerminate);
  const curesim::sim::ScenarioRun run = curesim::sim::RunScenario(scenario, &g_stop_requested);
  if (run.outcome.reason == curesim::sim::EndReason::kStopped) {
    std::cerr << "curesim: " << options.scenario_path << ": run stopped by a signal at t = "
              << run.history.time.back() << " s; no output written\n";
    return kExitRunFailed;
  }

  const std::string yaml = curesim::config::ScenarioToYaml(scenario);
  const auto metrics = run.metrics.Named();
  curesim::io::Provenance provenance;
  provenance.command_line = command_line;
  provenance.created = UtcNowIso8601();
  provenance.host = HostName();
  provenance.seed = scenario.seed;
  provenance.status = run.Status();
  curesim::io::WriteRunFile(path, {run.history, metrics, yaml, provenance});

  if (!options.quiet) {
    std::printf("%s: %s, %d control steps, status: %s\n", path.c_str(),
                curesim::sim::ToString(run.outcome.reason).c_str(), run.outcome.control_steps,
                provenance.status.c_str());
    for (const auto& [name, value] : metrics) std::printf("  %-20s %.6g\n", name.c_str(), value);
  }
  return kExitOk;
}

int Check(const std::string& scenario_path, const std::vector<std::string>& sets) {
  const auto scenario = curesim::config::LoadScenarioFile(scenario_path, ToOverrides(sets));
  std::cout << curesim::config::ScenarioToYaml(scenario);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"curesim: simulate, estimate and control UV curing with a moving source"};
  app.require_subcommand(1);

  RunOptions run_options;
  CLI::App* run = app.add_subcommand("run", "run one scenario and write its HDF5 file");
  run->add_option("scenario", run_options.scenario_path, "scenario YAML file")->required();
  run->add_option("-o,--output", run_options.output_path, "output HDF5 file (default output.path)");
  run->add_option("--set", run_options.sets, "override KEY=VALUE (dotted key; repeatable)");
  run->add_option("--seed", run_options.seed, "camera-noise seed (overrides the scenario's)");
  run->add_flag("-q,--quiet", run_options.quiet, "print nothing on success");

  std::string check_path;
  std::vector<std::string> check_sets;
  CLI::App* check = app.add_subcommand("check", "validate a scenario and print it resolved");
  check->add_option("scenario", check_path, "scenario YAML file")->required();
  check->add_option("--set", check_sets, "override KEY=VALUE (dotted key; repeatable)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "curesim: " << e.what() << "\n" << "run 'curesim --help' for usage\n";
    return kExitBadInput;
  }

  try {
    if (*run) return Run(run_options, JoinCommandLine(argc, argv));
    if (*check) return Check(check_path, check_sets);
  } catch (const curesim::config::InputError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << "curesim: " << d.Format() << "\n";
    return kExitBadInput;
  } catch (const curesim::sim::NumericalError& e) {
    std::cerr << "curesim: run failed: " << e.what() << "\n";
    return kExitRunFailed;
  } catch (const std::exception& e) {
    std::cerr << "curesim: " << e.what() << "\n";
    return kExitRunFailed;
  }
  return kExitBadInput;
}
