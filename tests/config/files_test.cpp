// The shipped files: configs/default.yaml is exactly Scenario{}, every file in configs/ and
// scenarios/ validates, and every scenario survives ScenarioToYaml -> LoadScenarioText unchanged.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "support/config_helpers.hpp"

namespace curesim::config {
namespace {

using testing::Flatten;
using testing::SourcePath;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Each line's indentation and key, without values and comments: the shape of a YAML file.
std::vector<std::string> KeySkeleton(const std::string& yaml) {
  std::vector<std::string> keys;
  std::istringstream lines(yaml);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#') continue;
    keys.push_back(line.substr(0, line.find(':')));
  }
  return keys;
}

std::vector<std::string> YamlFilesIn(const std::string& directory) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(SourcePath(directory))) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  }
  return files;
}

TEST(ConfigFiles, DefaultYamlIsTheDefaultScenario) {
  const Scenario loaded = LoadScenarioFile(SourcePath("configs/default.yaml"));
  EXPECT_EQ(ScenarioToYaml(loaded), ScenarioToYaml(Scenario{}));
  EXPECT_EQ(Flatten(loaded), Flatten(Scenario{}));
}

// The skeleton without the keys under `model:`, which repeats material's and source's: the
// defaults file lists those once, as the truth's, and leaves the model empty (equal to them).
std::vector<std::string> WithoutModelKeys(const std::vector<std::string>& skeleton) {
  std::vector<std::string> keys;
  bool in_model = false;
  for (const std::string& key : skeleton) {
    if (key.front() != ' ') in_model = key == "model";
    if (!in_model || key == "model") keys.push_back(key);
  }
  return keys;
}

TEST(ConfigFiles, DefaultYamlListsEveryKeyInOrder) {
  const std::vector<std::string> resolved = KeySkeleton(ScenarioToYaml(Scenario{}));
  ASSERT_NE(std::find(resolved.begin(), resolved.end(), "  material"), resolved.end());
  EXPECT_EQ(KeySkeleton(ReadText(SourcePath("configs/default.yaml"))), WithoutModelKeys(resolved));
}

TEST(ConfigFiles, EveryShippedFileValidates) {
  std::vector<std::string> files = YamlFilesIn("configs");
  const std::vector<std::string> scenarios = YamlFilesIn("scenarios");
  EXPECT_GE(scenarios.size(), 3u);
  files.insert(files.end(), scenarios.begin(), scenarios.end());
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    try {
      LoadScenarioFile(file);
    } catch (const InputError& e) {
      ADD_FAILURE() << e.what();
    }
  }
}

TEST(ConfigFiles, ShippedScenariosAreThePapersThree) {
  const Scenario low = LoadScenarioFile(SourcePath("scenarios/uniform-low.yaml"));
  const Scenario high = LoadScenarioFile(SourcePath("scenarios/uniform-high.yaml"));
  const Scenario uneven = LoadScenarioFile(SourcePath("scenarios/uneven.yaml"));
  EXPECT_EQ(low.setpoint.cure, 0.5);
  EXPECT_EQ(high.setpoint.cure, 0.8);
  EXPECT_EQ(uneven.setpoint.cure, 0.6);
  for (const Scenario* s : {&low, &high, &uneven}) {
    SCOPED_TRACE(s->name);
    EXPECT_EQ(s->time.t_end, 12.0);
    EXPECT_EQ(s->controller.type, ControllerType::kMpc);
    EXPECT_EQ(s->controller.mpc.formulation, MpcFormulation::kTracking);
    EXPECT_EQ(s->estimator.type, EstimatorType::kDekf);
    EXPECT_EQ(ResolvedOutputPath(*s), "results/" + s->name + ".h5");
  }
  EXPECT_EQ(low.target.absorption.values, std::vector<double>{1.0});
  EXPECT_EQ(high.target.absorption.values, std::vector<double>{1.0});
  EXPECT_EQ(uneven.target.absorption.x,
            (std::vector<double>{0.0, 0.33, 0.35, 0.55, 0.57, 0.78, 0.8, 1.0, 1.02, 1.4}));
  EXPECT_EQ(uneven.target.absorption.values,
            (std::vector<double>{1.0, 1.0, 0.6, 0.6, 1.0, 1.0, 1.4, 1.4, 1.0, 1.0}));
}

TEST(ScenarioToYaml, RoundTripsTheDefaultsAndEveryShippedScenario) {
  std::vector<Scenario> scenarios = {Scenario{}};
  for (const std::string& file : YamlFilesIn("scenarios"))
    scenarios.push_back(LoadScenarioFile(file));
  for (const Scenario& s : scenarios) {
    SCOPED_TRACE(s.name);
    const std::string yaml = ScenarioToYaml(s);
    EXPECT_EQ(Flatten(LoadScenarioText(yaml, "resolved.yaml")), Flatten(s)) << yaml;
  }
}

// yaml-cpp's own text for the document `yaml`: its tree re-emitted (block mappings, the flow
// sequences kept flow, every scalar's style chosen again), as ScenarioToYaml's text was made
// before it wrote the text itself.
std::string YamlCppText(const std::string& yaml) {
  YAML::Emitter out;
  out << YAML::Load(yaml);
  return std::string(out.c_str()) + "\n";
}

TEST(ScenarioToYaml, IsTheTextYamlCppWrites) {
  std::vector<Scenario> scenarios = {Scenario{}};
  for (const std::string& file : YamlFilesIn("scenarios"))
    scenarios.push_back(LoadScenarioFile(file));
  // Strings that yaml-cpp quotes, and some it does not.
  for (const char* text : {"a: b",       "x #y",
                           "null",       "NULL",
                           "~",          "-",
                           "",           "h\xc3\xa9llo",
                           "true",       "-x",
                           "+1",         "1e5",
                           "[a]",        "{a}",
                           "@a",         "a,b",
                           " lead",      "trail ",
                           "a\nb",       "'q'",
                           "say \"hi\"", "results/x y.h5",
                           "-3",         ".5",
                           "a:b",        "?",
                           "#",          "a\tb",
                           "0x1F",       "%a",
                           "!a",         "&a",
                           "*a",         "|",
                           ">",          "---",
                           "..."}) {
    Scenario s;
    s.name = text;
    s.output.path = text;
    scenarios.push_back(s);
  }
  for (const Scenario& s : scenarios) {
    SCOPED_TRACE(s.name);
    const std::string yaml = ScenarioToYaml(s);
    EXPECT_EQ(yaml, YamlCppText(yaml));
  }
}

TEST(ScenarioToYaml, RoundTripsNumbersExactly) {
  Scenario s;
  s.setpoint.cure = 0.1 + 0.2;  // 0.30000000000000004
  s.source.wavelength = 1.0 / 3.0 * 1e-6;
  s.material.heat_capacity = 5.96e7 + 1e-8;
  s.controller.schedule = {{0.0, 1.0 / 7.0}, {0.2, 0.1}, {300.0, 299.99999999999994}};
  s.target.absorption = {{0.0, 1.4 / 3.0, 1.4}, {1.0, 0.6, 1.0}};
  s.name = "true";
  s.output.path = "~";
  const std::string yaml = ScenarioToYaml(s);
  EXPECT_EQ(Flatten(LoadScenarioText(yaml, "resolved.yaml")), Flatten(s)) << yaml;
}

TEST(ScenarioToYaml, PrintsEveryKeyInBlockStyle) {
  const std::string yaml = ScenarioToYaml(Scenario{});
  for (const char* line : {"name: scenario\n", "seed: 1\n", "time:\n  t_end: 12.0\n",
                           "  absorption: 1.0\n", "  wavelength: 3.65e-07\n", "  bleaching: true\n",
                           "  type: open_loop\n", "  schedule:\n    t: []\n", "  path: \"\"\n"}) {
    EXPECT_NE(yaml.find(line), std::string::npos) << line << " not in\n" << yaml;
  }
  Scenario table;
  table.target.absorption = {{0.0, 1.4}, {1.0, 0.5}};
  EXPECT_NE(ScenarioToYaml(table).find("  absorption:\n    x: [0.0, 1.4]\n    eta: [1.0, 0.5]\n"),
            std::string::npos);
}

}  // namespace
}  // namespace curesim::config
