// Regression against the committed golden files: every case of tests/golden/cases.txt is rerun
// with the current build and compared with `curesim compare` and tests/golden/tolerances.yaml.
// The cases come from the same file scripts/update-golden.sh reads, so regenerating the golden
// files (after an intended, reviewed change of behaviour) never needs an edit here.
//
// And the proof that the comparison catches a change: a 0.05 % perturbation of one parameter,
// against an unperturbed run of the same build (not against the golden file, so the proof holds
// while the golden files are stale).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/config/tolerances.hpp"
#include "curesim/io/compare.hpp"
#include "support/command.hpp"
#include "support/hdf5_reader.hpp"
#include "support/test_directory.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;

struct GoldenCase {
  std::string name;
  std::string scenario;   // relative to the source root
  std::string arguments;  // of `curesim run`
};

// How GoogleTest names the parameter in test listings (instead of a byte dump).
void PrintTo(const GoldenCase& c, std::ostream* out) { *out << c.name; }

const fs::path kSourceDir = CURESIM_SOURCE_DIR;
const fs::path kGoldenDir = kSourceDir / "tests" / "golden";
const std::string kUpdateHint =
    "\nIf this change of behaviour is intended: review it (plot before and after), then run "
    "scripts/update-golden.sh and commit the new files (README, \"Comparing runs\").";

std::vector<GoldenCase> ReadCases() {
  std::vector<GoldenCase> cases;
  std::ifstream in(kGoldenDir / "cases.txt");
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    GoldenCase c;
    if (!(words >> c.name) || c.name.starts_with('#')) continue;
    words >> c.scenario;
    std::getline(words >> std::ws, c.arguments);
    cases.push_back(c);
  }
  return cases;
}

// Runs a case with the current build into `dir`; extra arguments go after the case's own.
fs::path RunCase(const GoldenCase& c, const fs::path& dir, const std::string& extra = "",
                 const std::string& file_name = "") {
  const fs::path out = dir / (file_name.empty() ? c.name + ".h5" : file_name);
  const auto r =
      testing::RunCuresim("run " + testing::ShellWord(kSourceDir / c.scenario) + " " + c.arguments +
                              " " + extra + " -o " + testing::ShellWord(out) + " --quiet",
                          dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

GoldenCase CaseNamed(const std::string& name) {
  for (const GoldenCase& c : ReadCases()) {
    if (c.name == name) return c;
  }
  ADD_FAILURE() << "no case " << name << " in tests/golden/cases.txt";
  return {};
}

class Golden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(Golden, CurrentBuildMatchesTheGoldenFile) {
  const GoldenCase& c = GetParam();
  const fs::path golden = kGoldenDir / (c.name + ".h5");
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing; scripts/update-golden.sh writes it";
  const testing::TestDirectory directory("golden-" + c.name);
  const fs::path& dir = directory.path();
  const fs::path result = RunCase(c, dir);
  const auto r = testing::RunCuresim("compare " + testing::ShellWord(golden) + " " +
                                         testing::ShellWord(result) + " --tolerances " +
                                         testing::ShellWord(kGoldenDir / "tolerances.yaml"),
                                     dir);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err << kUpdateHint;
}

INSTANTIATE_TEST_SUITE_P(Cases, Golden, ::testing::ValuesIn(ReadCases()),
                         [](const ::testing::TestParamInfo<GoldenCase>& info) {
                           std::string name = info.param.name;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// A model written out equal to the truth (every model key given, G not estimated, as the cases
// run) is the exact model the cases run with: the same file, bit for bit, as the case itself,
// which the test above holds to the golden file.
TEST_P(Golden, AModelWrittenOutEqualToTheTruthReproducesTheCaseBitForBit) {
  const GoldenCase& c = GetParam();
  const testing::TestDirectory directory("golden-model-" + c.name);
  const fs::path& dir = directory.path();
  const config::Scenario truth = config::LoadScenarioFile((kSourceDir / c.scenario).string());
  ASSERT_EQ(truth.estimator.dekf.thermal_gain_initial_std, 0.0);
  const config::MaterialConfig& m = truth.material;
  const auto set = [](const std::string& key, double value) {
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", value);
    return " --set model." + key + "=" + text;
  };
  const std::string model =
      set("material.kp_over_sqrt_kt", m.kp_over_sqrt_kt) +
      set("material.quantum_yield", m.quantum_yield) +
      set("material.absorptivity", m.absorptivity) +
      set("material.photoinitiator", m.photoinitiator) +
      set("material.monomer_initial", m.monomer_initial) + set("material.enthalpy", m.enthalpy) +
      set("material.heat_capacity", m.heat_capacity) +
      set("material.conductivity", m.conductivity) + set("material.heat_loss", m.heat_loss) +
      set("material.ambient_temperature", m.ambient_temperature) +
      set("material.initial_temperature", m.initial_temperature) +
      " --set model.material.bleaching=" + (m.bleaching ? "true" : "false") +
      set("source.distance", truth.source.distance) +
      set("source.power_max", truth.source.power_max) +
      set("source.wavelength", truth.source.wavelength);
  const fs::path plain = RunCase(c, dir);
  const fs::path written = RunCase(c, dir, model, "model-written.h5");
  const auto r = testing::RunCuresim("compare " + testing::ShellWord(plain) + " " +
                                         testing::ShellWord(written) + " --rtol 0 --atol 0",
                                     dir);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

TEST(GoldenCases, EveryShippedScenarioHasAGoldenCase) {
  const std::vector<GoldenCase> cases = ReadCases();
  ASSERT_FALSE(cases.empty());
  for (const auto& entry : fs::directory_iterator(kSourceDir / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string scenario = "scenarios/" + entry.path().filename().string();
    EXPECT_TRUE(std::any_of(cases.begin(), cases.end(),
                            [&](const GoldenCase& c) { return c.scenario == scenario; }))
        << scenario << " has no line in tests/golden/cases.txt";
  }
}

TEST(GoldenCases, GoldenFilesAreSmall) {
  std::uintmax_t total = 0;
  for (const GoldenCase& c : ReadCases()) {
    const fs::path golden = kGoldenDir / (c.name + ".h5");
    if (fs::exists(golden)) total += fs::file_size(golden);
  }
  EXPECT_LT(total, 1024u * 1024u) << "shorten the cases in tests/golden/cases.txt";
}

TEST(GoldenPerturbation, CompareCatchesASmallParameterChangeAndPointsAtIt) {
  const GoldenCase c = CaseNamed("uneven");
  const testing::TestDirectory directory("golden-perturbation");
  const fs::path& dir = directory.path();
  const fs::path baseline = RunCase(c, dir);
  const fs::path perturbed =
      RunCase(c, dir, "--set material.kp_over_sqrt_kt=0.1861", "perturbed.h5");  // 0.186 + 0.05 %

  // The command: exit 1 (not an error), the report names the dataset and where.
  const std::string tolerances = testing::ShellWord(kGoldenDir / "tolerances.yaml");
  const auto r =
      testing::RunCuresim("compare " + testing::ShellWord(baseline) + " " +
                              testing::ShellWord(perturbed) + " --tolerances " + tolerances,
                          dir);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const auto row = r.out.find("DIFFERS  /plant/cure ");
  ASSERT_NE(row, std::string::npos) << r.out;
  const std::string line = r.out.substr(row, r.out.find('\n', row) - row);
  EXPECT_NE(line.find(" at t="), std::string::npos) << line;
  EXPECT_NE(line.find(" s, x="), std::string::npos) << line;
  const auto json =
      testing::RunCuresim("compare " + testing::ShellWord(baseline) + " " +
                              testing::ShellWord(perturbed) + " --json --tolerances " + tolerances,
                          dir);
  EXPECT_EQ(json.exit_code, 1);
  EXPECT_NE(json.out.find("\"verdict\": \"differs\""), std::string::npos) << json.out;

  // The library: the reported location is where |r - g| is largest, with its time and x.
  io::CompareOptions options;
  options.tolerances = config::LoadToleranceFile((kGoldenDir / "tolerances.yaml").string());
  const io::CompareReport report =
      io::CompareRunFiles(baseline.string(), perturbed.string(), options);
  const auto item = std::find_if(report.items.begin(), report.items.end(),
                                 [](const auto& i) { return i.path == "/plant/cure"; });
  ASSERT_NE(item, report.items.end());
  EXPECT_EQ(item->status, io::ItemStatus::kDiffers);
  ASSERT_TRUE(item->max_abs_error);

  const support::H5Reader g(baseline.string());
  const support::H5Reader p(perturbed.string());
  const auto golden_cure = g.ReadDoubles("/plant/cure");
  const auto result_cure = p.ReadDoubles("/plant/cure");
  const auto time = g.ReadDoubles("/time").values;
  const auto x = g.ReadDoubles("/x").values;
  std::size_t worst = 0;
  for (std::size_t i = 0; i < golden_cure.values.size(); ++i) {
    if (std::abs(result_cure.values[i] - golden_cure.values[i]) >
        std::abs(result_cure.values[worst] - golden_cure.values[worst])) {
      worst = i;
    }
  }
  const std::size_t n = x.size();
  EXPECT_EQ(item->max_abs_error->index, (std::vector<std::uint64_t>{worst / n, worst % n}));
  EXPECT_EQ(item->max_abs_error->time_s, time[worst / n]);
  EXPECT_EQ(item->max_abs_error->x_m, x[worst % n]);
  const config::Tolerance t = *item->tolerance;
  EXPECT_GT(item->max_abs_error->error,
            100 * (t.atol + t.rtol * std::abs(item->max_abs_error->golden)))
      << "the change must fail by a wide margin, not by luck";
}

}  // namespace
}  // namespace curesim
