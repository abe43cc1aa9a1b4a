// The `sample:` section of sweep files (config/sweep_file.hpp): where the samples sit in the run
// order, the drawn values as override texts that read back bit for bit, what the draws depend on,
// and strict validation with positions, for the section and for the drawn values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "curesim/common/text.hpp"
#include "curesim/config/load.hpp"
#include "curesim/config/parameter_draws.hpp"
#include "curesim/config/sweep_file.hpp"
#include "support/command.hpp"
#include "support/sweep_helpers.hpp"
#include "support/test_directory.hpp"

namespace curesim::config {
namespace {

namespace fs = std::filesystem;
using testing::SweepErrors;
using testing::TestDirectory;
using testing::WriteFile;
using testing::WriteSmallBase;

const SweepOverride* Find(const SweepRun& run, const std::string& key) {
  for (const SweepOverride& o : run.overrides) {
    if (o.key == key) return &o;
  }
  return nullptr;
}

Sweep Load(const fs::path& file, const std::string& text) {
  WriteFile(file, text);
  return LoadSweepFile(file.string());
}

// Two draws under a 2 x 2 x samples x 2 structure (the base's power_max is 300 W).
std::string TwoDrawSweep(const std::string& method, int seed = 7, int count = 3) {
  return "scenario: base.yaml\n"
         "cases:\n"
         "  - {setpoint.cure: 0.5}\n"
         "  - {setpoint.cure: 0.6}\n"
         "grid:\n"
         "  actuator.velocity_max: [0.25, 0.3]\n"
         "sample:\n"
         "  count: " +
         std::to_string(count) +
         "\n"
         "  seed: " +
         std::to_string(seed) +
         "\n"
         "  method: " +
         method +
         "\n"
         "  draws:\n"
         "    controller.power: {uniform: [200, 300]}\n"
         "    material.kp_over_sqrt_kt: {log_normal: {median: 0.186, sigma: 0.2}}\n"
         "seeds: [4, 5]\n";
}

const std::vector<ParameterDraw> kTwoDraws = {
    {"controller.power", UniformDistribution{200, 300}},
    {"material.kp_over_sqrt_kt", LogNormalDistribution{0.186, 0.2}}};

TEST(SweepSample, RunsAreCasesThenGridThenSamplesThenSeeds) {
  const TestDirectory dir("sweep-sample-order");
  WriteSmallBase(dir.path());
  for (const auto& [name, method] :
       {std::pair{"random", SamplingMethod::kRandom},
        std::pair{"latin_hypercube", SamplingMethod::kLatinHypercube}}) {
    SCOPED_TRACE(name);
    const Sweep sweep = Load(dir / "s.yaml", TwoDrawSweep(name));
    ASSERT_EQ(sweep.runs.size(), 2u * 2u * 3u * 2u);
    EXPECT_EQ(sweep.samples_per_point, 3u);
    EXPECT_EQ(sweep.seeds_per_point, 2u);
    EXPECT_EQ(sweep.RunsPerPoint(), 6u);
    EXPECT_EQ(sweep.override_keys,
              (std::vector<std::string>{"setpoint.cure", "actuator.velocity_max",
                                        "controller.power", "material.kp_over_sqrt_kt"}));
    EXPECT_EQ(sweep.drawn_keys,
              (std::vector<std::string>{"controller.power", "material.kp_over_sqrt_kt"}));
    const auto draws = DrawParameters(kTwoDraws, 3, 7, method);
    for (std::size_t r = 0; r < sweep.runs.size(); ++r) {
      SCOPED_TRACE(r);
      const SweepRun& run = sweep.runs[r];
      const std::size_t sample = (r / 2) % 3;
      ASSERT_EQ(run.overrides.size(), 4u) << "case, grid, then the draws in the order written";
      EXPECT_EQ(run.overrides[0].value, r / 12 == 0 ? "0.5" : "0.6");
      EXPECT_EQ(run.overrides[1].value, (r / 6) % 2 == 0 ? "0.25" : "0.3");
      EXPECT_EQ(run.overrides[2].key, "controller.power");
      EXPECT_EQ(run.overrides[3].key, "material.kp_over_sqrt_kt");
      EXPECT_EQ(run.overrides[2].value, common::ShortestText(draws[sample][0]));
      EXPECT_EQ(run.overrides[3].value, common::ShortestText(draws[sample][1]));
      // Bit for bit in the resolved scenario.
      EXPECT_EQ(run.scenario.controller.power, draws[sample][0]);
      EXPECT_EQ(run.scenario.material.kp_over_sqrt_kt, draws[sample][1]);
      EXPECT_EQ(run.seed, r % 2 == 0 ? 4 : 5);
    }
  }
}

// What `--list` prints, `curesim run --set KEY=VALUE`, gives the same resolved scenario.
TEST(SweepSample, DrawnTextsReproduceEachRunThroughSet) {
  const TestDirectory dir("sweep-sample-texts");
  const fs::path base = WriteSmallBase(dir.path());
  const Sweep sweep = Load(dir / "s.yaml", TwoDrawSweep("random", 7, 5));
  for (const SweepRun& run : sweep.runs) {
    std::vector<Override> overrides;
    for (const SweepOverride& o : run.overrides) overrides.push_back({o.Assignment()});
    overrides.push_back({"seed=" + std::to_string(run.seed)});
    const Scenario direct = LoadScenarioFile(base.string(), overrides);
    EXPECT_EQ(ScenarioToYaml(direct), ScenarioToYaml(run.scenario));
    EXPECT_EQ(direct.controller.power, run.scenario.controller.power);
    EXPECT_EQ(std::stod(Find(run, "controller.power")->value), run.scenario.controller.power);
  }
}

TEST(SweepSample, SameFileGivesTheSameDrawsAndAnotherSeedOthers) {
  const TestDirectory dir("sweep-sample-seed");
  WriteSmallBase(dir.path());
  const Sweep a = Load(dir / "s.yaml", TwoDrawSweep("latin_hypercube", 7));
  const Sweep again = Load(dir / "s.yaml", TwoDrawSweep("latin_hypercube", 7));
  const Sweep other = Load(dir / "s.yaml", TwoDrawSweep("latin_hypercube", 8));
  for (std::size_t r = 0; r < a.runs.size(); ++r) {
    EXPECT_EQ(ScenarioToYaml(a.runs[r].scenario), ScenarioToYaml(again.runs[r].scenario));
    EXPECT_NE(a.runs[r].scenario.controller.power, other.runs[r].scenario.controller.power);
  }
}

// A key's draws depend on (sample.seed, the key, the sample index) only: a key added before it
// leaves them unchanged.
TEST(SweepSample, AddingAKeyLeavesTheOtherKeysDraws) {
  const TestDirectory dir("sweep-sample-add-key");
  WriteSmallBase(dir.path());
  const std::string head = "scenario: base.yaml\nsample:\n  count: 20\n  seed: 3\n  draws:\n";
  const std::string power = "    controller.power: {normal: {mean: 250, std: 10}}\n";
  const Sweep one = Load(dir / "s.yaml", head + power);
  const Sweep two =
      Load(dir / "s.yaml", head + "    source.distance: {uniform: [0.045, 0.055]}\n" + power);
  ASSERT_EQ(one.runs.size(), 20u);
  ASSERT_EQ(two.runs.size(), 20u);
  for (std::size_t r = 0; r < 20; ++r) {
    EXPECT_EQ(Find(one.runs[r], "controller.power")->value,
              Find(two.runs[r], "controller.power")->value);
  }
}

TEST(SweepSample, SectionErrorsNameTheKeyAtTheirPosition) {
  const TestDirectory dir("sweep-sample-errors");
  WriteSmallBase(dir.path());
  const fs::path file = dir / "s.yaml";
  const std::string f = file.string();
  const std::string errors =
      SweepErrors(file,
                  "scenario: base.yaml\n"
                  "set: {controller.power: 250}\n"
                  "sample:\n"
                  "  count: 0\n"
                  "  seed: -1\n"
                  "  method: sobol\n"
                  "  extra: 1\n"
                  "  draws:\n"
                  "    controller.power: {uniform: [200, 300]}\n"
                  "    material.enthalpy: {normal: {mean: 8.0e4, std: 0}}\n"
                  "    material.kp_over_sqrt_kt: {log_normal: {median: -1, sigma: 0}}\n"
                  "    source.distance: {uniform: [0.055, 0.045]}\n"
                  "    source.power_max: {uniform: [1, 2, 3]}\n"
                  "    material.heat_loss: {normal: {mean: 1, std: 1}, uniform: [0, 1]}\n"
                  "    material.conductivity: {nromal: {mean: 1, std: 1}}\n"
                  "    material.quantum_yield: {normal: {mean: 1, sd: 1}}\n"
                  "    material.absorptivity: {}\n"
                  "    material.photoinitiator: 3\n"
                  "    material.monomer_initial: {uniform: [1, .inf]}\n");
  for (const std::string& expected : {
           f + ":4:10: sample.count = 0 must be in [1, 100000]",
           f + ":5:9: sample.seed = -1 must be >= 0",
           f + ":6:11: sample.method = sobol must be one of: random, latin_hypercube",
           f + ":7:3: sample.extra: unknown key; expected one of: count, seed, method, draws",
           f + ":9:5: sample.draws: 'controller.power' is also given in set at line 2, column 7;"
               " a key may be set in only one of set, cases, grid and sample.draws",
           f + ":10:52: sample.draws.material.enthalpy.normal.std = 0 must be > 0",
           f + ":11:53: sample.draws.material.kp_over_sqrt_kt.log_normal.median = -1 must be > 0",
           f + ":11:64: sample.draws.material.kp_over_sqrt_kt.log_normal.sigma = 0 must be > 0",
           f + ":12:32: sample.draws.source.distance.uniform = [0.055, 0.045] must have LO < HI",
           f + ":13:33: sample.draws.source.power_max.uniform: expected [LO, HI], two numbers, "
               "got a sequence of 3",
           f + ":14:53: sample.draws.material.heat_loss: exactly one distribution per key; "
               "'uniform' is a second one after 'normal'",
           f + ":15:29: sample.draws.material.conductivity.nromal: unknown distribution; did you "
               "mean 'normal'?",
           f + ":16:38: sample.draws.material.quantum_yield.normal: missing key 'std'",
           f + ":16:48: sample.draws.material.quantum_yield.normal.sd: unknown key; did you mean "
               "'std'?",
           f + ":17:28: sample.draws.material.absorptivity: expected one distribution "
               "{normal: {mean: M, std: S}}, {uniform: [LO, HI]} or "
               "{log_normal: {median: M, sigma: S}}, got an empty mapping",
           f + ":18:30: sample.draws.material.photoinitiator: expected one distribution "
               "{normal: {mean: M, std: S}}, {uniform: [LO, HI]} or "
               "{log_normal: {median: M, sigma: S}}, got '3'",
           f + ":19:45: sample.draws.material.monomer_initial.uniform[1] = .inf must be a finite "
               "number",
       }) {
    EXPECT_NE((errors + "\n").find(expected + "\n"), std::string::npos) << expected << "\nin\n"
                                                                        << errors;
  }

  const std::string missing = SweepErrors(file, "scenario: base.yaml\nsample:\n  count: 2\n");
  EXPECT_NE(missing.find(f + ":3:3: sample: missing key 'seed'"), std::string::npos) << missing;
  EXPECT_NE(missing.find(f + ":3:3: sample: missing key 'draws'"), std::string::npos) << missing;
  const std::string empty =
      SweepErrors(file, "scenario: base.yaml\nsample: {count: 2, seed: 1, draws: {}}\n");
  EXPECT_NE(empty.find(f + ":2:36: sample.draws: expected a mapping of dotted keys to "
                           "distributions"),
            std::string::npos)
      << empty;
  const std::string too_many = SweepErrors(
      file,
      "scenario: base.yaml\ngrid: {setpoint.cure: [0.4, 0.5]}\n"
      "sample: {count: 60000, seed: 1, draws: {controller.power: {uniform: [200, 300]}}}\n");
  EXPECT_NE(too_many.find(f + ":1:1: the sweep has more than 100000 runs"), std::string::npos)
      << too_many;
}

// Draw keys are override keys: an unknown part where it is written, a non-number key as such.
TEST(SweepSample, DrawKeysAreValidatedLikeOverrideKeys) {
  const TestDirectory dir("sweep-sample-keys");
  WriteSmallBase(dir.path());
  const fs::path file = dir / "s.yaml";
  const std::string f = file.string();
  const std::string head = "scenario: base.yaml\nsample:\n  count: 5\n  seed: 1\n  draws:\n";
  const std::string unknown =
      SweepErrors(file, head +
                            "    material.cuer: {normal: {mean: 1, std: 1}}\n"
                            "    target.cells: {uniform: [10, 20]}\n");
  EXPECT_NE(unknown.find(f + ":6:14: material.cuer: unknown key; expected one of: "),
            std::string::npos)
      << unknown;
  // An integer key cannot take a drawn real number: reported once, for the first run.
  EXPECT_NE(unknown.find(f + ":7:19: target.cells: expected an integer, got '"), std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("(drawn for sample 0, run 0; the draw fails in 5 of the 5 runs)"),
            std::string::npos)
      << unknown;
  const std::string seed = SweepErrors(file, head + "    seed: {normal: {mean: 1, std: 1}}\n");
  EXPECT_NE(seed.find(f + ":6:5: sample.draws: 'seed': the seed of each run is given by 'seeds'"),
            std::string::npos)
      << seed;
}

TEST(SweepSample, NonFiniteDrawIsAnErrorAtItsDistribution) {
  const TestDirectory dir("sweep-sample-non-finite");
  WriteSmallBase(dir.path());
  const fs::path file = dir / "s.yaml";
  const auto draws = DrawParameters({{"material.heat_loss", LogNormalDistribution{1, 1000}}}, 50, 2,
                                    SamplingMethod::kRandom);
  std::size_t first = 0;
  while (first < draws.size() && std::isfinite(draws[first][0])) ++first;
  ASSERT_LT(first, draws.size()) << "the test needs a draw beyond the largest double";
  const std::string errors = SweepErrors(
      file,
      "scenario: base.yaml\n"
      "sample: {count: 50, seed: 2, draws: {material.heat_loss: {log_normal: {median: 1, sigma: "
      "1000}}}}\n");
  EXPECT_EQ(errors, file.string() + ":2:58: sample.draws.material.heat_loss: the draw of sample " +
                        std::to_string(first) +
                        " is inf: the distribution is too wide for a double");
}

// A drawn value out of its key's bounds fails the whole sweep, once, at its distribution, naming
// the first run and sample where it fails and how many runs fail.
TEST(SweepSample, BadDrawFailsTheSweepAtItsDistributionNamingTheRunOnce) {
  const TestDirectory dir("sweep-sample-bad-draw");
  WriteSmallBase(dir.path());  // source.power_max = 300
  const fs::path file = dir / "s.yaml";
  WriteFile(file,
            "scenario: base.yaml\n"
            "grid: {setpoint.cure: [0.5, 0.6, 0.7]}\n"
            "sample: {count: 400, seed: 1, draws: {controller.power: {normal: {mean: 250, std: "
            "30}}}}\n");
  const auto draws = DrawParameters({{"controller.power", NormalDistribution{250, 30}}}, 400, 1,
                                    SamplingMethod::kRandom);
  std::size_t first = draws.size();
  std::size_t failing = 0;
  for (std::size_t i = 0; i < draws.size(); ++i) {
    if (draws[i][0] <= 300) continue;
    ++failing;
    if (first == draws.size()) first = i;
  }
  ASSERT_LT(first, draws.size()) << "the test needs a draw above 300";
  try {
    LoadSweepFile(file.string());
    FAIL() << "expected an InputError";
  } catch (const common::InputError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what();
    EXPECT_EQ(e.diagnostics()[0].Format(),
              file.string() + ":3:57: controller.power = " + common::ShortestText(draws[first][0]) +
                  " must be <= source.power_max = 300 (drawn for sample " + std::to_string(first) +
                  ", run " + std::to_string(first) + "; the draw fails in " +
                  std::to_string(3 * failing) + " of the 1200 runs)");
  }
}

}  // namespace
}  // namespace curesim::config
