// `curesim compare GOLDEN RESULT [--rtol R] [--atol A] [--tolerances F] [--json]`.
//
// Exit codes follow diff and h5diff: 0 within tolerance, 1 the files differ (a result, not an
// exception), 2 an error (usage, a missing or unreadable file, a bad tolerance file). Every error
// reaches main.cpp as common::InputError, which it maps to 2; main.cpp's other mapping (any other
// exception -> 1) would make an error look like "differs", so none escapes from here.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "curesim/config/load.hpp"
#include "curesim/config/tolerances.hpp"
#include "curesim/io/compare.hpp"

namespace curesim::app {
namespace {

struct CompareCommandOptions {
  std::string golden_path;
  std::string result_path;
  std::optional<double> rtol;
  std::optional<double> atol;
  std::string tolerances_path;
  bool json = false;
};

std::string Shortest(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

void RequireTolerance(const char* option, const std::optional<double>& value) {
  if (value && !(std::isfinite(*value) && *value >= 0.0)) {
    throw common::InputError(
        {{"compare", 0, 0, option, "= " + Shortest(*value) + " must be finite and >= 0"}});
  }
}

int Compare(const CompareCommandOptions& options) {
  try {
    RequireTolerance("--rtol", options.rtol);
    RequireTolerance("--atol", options.atol);
    io::CompareOptions compare;
    if (options.rtol) compare.defaults.rtol = *options.rtol;
    if (options.atol) compare.defaults.atol = *options.atol;
    if (!options.tolerances_path.empty()) {
      compare.tolerances = config::LoadToleranceFile(options.tolerances_path);
    }
    const io::CompareReport report =
        io::CompareRunFiles(options.golden_path, options.result_path, compare);
    std::cout << (options.json ? io::FormatCompareJson(report) : io::FormatCompareTable(report));
    return report.Differs() ? kExitRunFailed : kExitOk;
  } catch (const common::InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw common::InputError({{"compare", 0, 0, "", e.what()}});
  }
}

}  // namespace

Command AddCompareCommand(CLI::App& app) {
  auto options = std::make_shared<CompareCommandOptions>();
  CLI::App* compare = app.add_subcommand(
      "compare", "compare a run file with a golden run file (exit 0 same, 1 differs, 2 error)");
  compare->add_option("golden", options->golden_path, "golden HDF5 run file")->required();
  compare->add_option("result", options->result_path, "HDF5 run file to check")->required();
  compare->add_option("--rtol", options->rtol,
                      "relative tolerance where --tolerances sets none (default " +
                          Shortest(config::kDefaultRelativeTolerance) + ")");
  compare->add_option("--atol", options->atol,
                      "absolute tolerance where --tolerances sets none (default " +
                          Shortest(config::kDefaultAbsoluteTolerance) + ")");
  compare->add_option("--tolerances", options->tolerances_path,
                      "YAML file: path -> {rtol, atol} per dataset, group or attribute");
  compare->add_flag("--json", options->json, "print the report as JSON (schema in the README)");
  return {compare, [options] { return Compare(*options); }};
}

}  // namespace curesim::app
