// The sweep file of `curesim sweep` (sweep_file.hpp). It is parsed into the same document tree as a
// scenario; each run's overrides are nodes of that tree inserted into a copy of the base scenario's
// tree, so that a bad value is reported where the sweep file writes it, and read by the same
// Reader as a scenario.
//
// Loading runs in the steps of LoadSweepFile: parse the sweep file; read its keys; check that each
// override key is set in one place; count the runs; draw the samples (sweep_sample.hpp); parse
// the base scenario; expand and resolve every run; report every distinct problem
// (run_problems.hpp).
#include "curesim/config/sweep_file.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "curesim/common/errors.hpp"
#include "curesim/common/files.hpp"
#include "document.hpp"
#include "override_key.hpp"
#include "reader.hpp"
#include "run_problems.hpp"
#include "sweep_sample.hpp"

namespace curesim::config {

using common::InputError;

namespace {

// The source index of the sweep file in the sweep's diagnostics; 0 is the base scenario.
constexpr int kSweepSource = 1;

struct FixedOverride {
  OverrideKey key;
  const Node* value;
  std::string text;  // FlowText(*value)
};

struct GridAxis {
  OverrideKey key;
  std::vector<const Node*> values;
  std::vector<std::string> texts;
};

constexpr std::int64_t kMaxSeed = std::numeric_limits<std::int64_t>::max();

struct SeedValue {
  std::int64_t seed;
  Origin origin;
};

// Where a key was first given, for the rule that a key appears in one of set, cases, grid and
// sample.draws.
using KeyPlaces = std::map<std::string, std::pair<std::string, Origin>>;

void CheckSinglePlace(const OverrideKey& key, const std::string& where, KeyPlaces& places,
                      bool record, Diagnostics& diagnostics) {
  const auto found = places.find(key.key);
  if (found != places.end() && found->second.first != where) {
    diagnostics.Add(key.origin, where,
                    "'" + key.key + "' is also given in " + found->second.first + " at " +
                        Position(found->second.second) +
                        "; a key may be set in only one of set, cases, grid and sample.draws");
    return;
  }
  if (record && found == places.end()) places[key.key] = {where, key.origin};
}

// A mapping of overrides (`set`, one case): key -> any value.
std::vector<FixedOverride> ReadOverrideSet(const Node& node, const std::string& where,
                                           Diagnostics& diagnostics) {
  std::vector<FixedOverride> out;
  if (node.kind == Node::Kind::kNull) return out;
  if (node.kind != Node::Kind::kMapping) {
    diagnostics.Add(node.origin, where,
                    "expected a mapping of dotted keys to values, e.g. {setpoint.cure: 0.7}, got " +
                        Describe(node));
    return out;
  }
  for (const Entry* entry : UniqueEntries(node, where, diagnostics)) {
    if (auto key = ReadOverrideKey(*entry, where, diagnostics)) {
      out.push_back({std::move(*key), &entry->value, FlowText(entry->value)});
    }
  }
  return out;
}

std::vector<GridAxis> ReadGrid(const Node& node, Diagnostics& diagnostics) {
  std::vector<GridAxis> out;
  if (node.kind == Node::Kind::kNull) return out;
  if (node.kind != Node::Kind::kMapping) {
    diagnostics.Add(node.origin, "grid",
                    "expected a mapping of dotted keys to lists of values, e.g. "
                    "{setpoint.cure: [0.5, 0.6]}, got " +
                        Describe(node));
    return out;
  }
  for (const Entry* entry : UniqueEntries(node, "grid", diagnostics)) {
    auto key = ReadOverrideKey(*entry, "grid", diagnostics);
    if (!key) continue;
    const Node& values = entry->value;
    if (values.kind != Node::Kind::kSequence) {
      diagnostics.Add(values.origin, "grid",
                      "'" + key->key + "': expected a list of values, got " + Describe(values) +
                          " (a single value belongs in 'set')");
      continue;
    }
    if (values.items.empty()) {
      diagnostics.Add(values.origin, "grid", "'" + key->key + "': the list of values is empty");
      continue;
    }
    GridAxis axis{std::move(*key), {}, {}};
    for (const Node& value : values.items) {
      axis.values.push_back(&value);
      axis.texts.push_back(FlowText(value));
    }
    out.push_back(std::move(axis));
  }
  return out;
}

// `seeds: [1, 2, 3]`: distinct non-negative integers.
std::vector<SeedValue> ReadSeedList(const Node& node, Diagnostics& diagnostics) {
  std::vector<SeedValue> out;
  if (node.items.empty()) diagnostics.Add(node.origin, "seeds", "the list of seeds is empty");
  for (std::size_t i = 0; i < node.items.size(); ++i) {
    const Node& item = node.items[i];
    const std::string key_path = "seeds[" + std::to_string(i) + "]";
    const auto seed = ReadInteger(item, key_path, 0, kMaxSeed, diagnostics);
    if (!seed) continue;
    const auto first =
        std::find_if(out.begin(), out.end(), [&](const SeedValue& s) { return s.seed == *seed; });
    if (first != out.end()) {
      diagnostics.Add(
          item.origin, key_path,
          "= " + item.text + " is a duplicate; first given at " + Position(first->origin));
      continue;
    }
    out.push_back({*seed, item.origin});
  }
  return out;
}

// `seeds: {first: 1, count: 8}`: `first` defaults to 1.
std::vector<SeedValue> ReadSeedRange(const Node& node, Diagnostics& diagnostics) {
  std::vector<SeedValue> out;
  std::optional<std::int64_t> first = 1;
  std::optional<std::int64_t> count;
  bool count_given = false;
  for (const Entry* entry : UniqueEntries(node, "seeds", diagnostics)) {
    if (entry->key == "first") {
      first = ReadInteger(entry->value, "seeds.first", 0, kMaxSeed, diagnostics);
    } else if (entry->key == "count") {
      count_given = true;
      count = ReadInteger(entry->value, "seeds.count", 1, static_cast<std::int64_t>(kMaxSweepRuns),
                          diagnostics);
    } else {
      diagnostics.Add(entry->key_origin, JoinPath("seeds", entry->key),
                      UnknownKeyMessage(entry->key, {"first", "count"}));
    }
  }
  if (!count_given) {
    diagnostics.Add(node.origin, "seeds", "missing key 'count' (the number of seeds)");
  }
  if (!first || !count) return out;
  if (*first > kMaxSeed - (*count - 1)) {
    diagnostics.Add(node.origin, "seeds", "first + count - 1 does not fit in a 64-bit integer");
    return out;
  }
  for (std::int64_t i = 0; i < *count; ++i) out.push_back({*first + i, node.origin});
  return out;
}

// `seeds: [1, 2, 3]` or `seeds: {first: 1, count: 8}`; absent, no seeds.
std::vector<SeedValue> ReadSeeds(const Node& node, Diagnostics& diagnostics) {
  switch (node.kind) {
    case Node::Kind::kNull:
      return {};
    case Node::Kind::kSequence:
      return ReadSeedList(node, diagnostics);
    case Node::Kind::kMapping:
      return ReadSeedRange(node, diagnostics);
    case Node::Kind::kScalar:
      break;
  }
  diagnostics.Add(
      node.origin, "seeds",
      "expected a list of seeds [1, 2, 3] or {first: 1, count: 8}, got " + Describe(node));
  return {};
}

// `dir/../x.yaml` as `x.yaml` where that names the same file (not past a symbolic link).
std::string BaseScenarioPath(const std::string& sweep_path, const std::string& scenario) {
  const std::filesystem::path joined =
      std::filesystem::path(sweep_path).parent_path() / std::filesystem::path(scenario);
  const std::filesystem::path normal = joined.lexically_normal();
  std::error_code error;
  if (normal != joined && !std::filesystem::equivalent(normal, joined, error)) {
    return joined.string();
  }
  return normal.empty() ? joined.string() : normal.string();
}

// What a sweep file says, before anything is expanded. The override values point into the sweep
// file's tree.
struct SweepSpec {
  std::string name;
  std::optional<std::string> scenario;  // as written; absent: the key is missing
  Origin scenario_origin;
  std::vector<FixedOverride> set;
  std::vector<std::vector<FixedOverride>> cases;
  std::vector<GridAxis> grid;
  std::optional<SampleSection> sample;
  std::vector<std::vector<std::string>> draw_texts;  // [sample][draw], DrawTexts
  std::vector<SeedValue> seeds;

  std::size_t SampleCount() const { return sample ? sample->count : 1; }
};

// Where a run stands in cases x grid x samples x seeds.
struct RunPoint {
  std::size_t case_index = 0;
  std::vector<std::size_t> grid_index;  // one value index per grid axis
  std::size_t sample_index = 0;
  std::size_t seed_index = 0;
};

// The diagnostics of a sweep: the base scenario is source 0, the sweep file kSweepSource.
Diagnostics SweepDiagnostics(const std::string& scenario_path, const std::string& sweep_path) {
  Diagnostics diagnostics(scenario_path);
  diagnostics.AddSource(sweep_path);  // kSweepSource
  return diagnostics;
}

// Step 1: the sweep file's tree, a mapping.
Node ParseSweepDocument(const std::string& path, Diagnostics& diagnostics) {
  const std::string text = common::ReadInputFile(path, "sweep file");
  const TextSource source{kSweepSource, false, 0};
  Node root = ParseDocument(text, source, Origin{kSweepSource, 1, 1}, diagnostics, "");
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());
  if (root.kind != Node::Kind::kMapping) {
    diagnostics.Add(root.origin, "",
                    "expected a mapping with 'scenario' and any of 'name', 'set', 'cases', "
                    "'grid', 'sample', 'seeds', got " +
                        Describe(root));
    throw InputError(diagnostics.Sorted());
  }
  return root;
}

// `name:` names the output directory results/<name>/, so it must be a plain file name.
std::string ReadSweepName(const Node& value, Diagnostics& diagnostics) {
  const std::string name = ReadString(value, "name", diagnostics).value_or("");
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos) {
    diagnostics.Add(value.origin, "name",
                    "= '" + name +
                        "' must be a non-empty file name without '/' (it names the output "
                        "directory results/<name>/)");
  }
  return name;
}

// `cases:` a list of override sets.
std::vector<std::vector<FixedOverride>> ReadCases(const Node& value, Diagnostics& diagnostics) {
  std::vector<std::vector<FixedOverride>> cases;
  if (value.kind == Node::Kind::kNull) return cases;
  if (value.kind != Node::Kind::kSequence) {
    diagnostics.Add(
        value.origin, "cases",
        "expected a list of override sets, e.g. [{setpoint.cure: 0.7}], got " + Describe(value));
    return cases;
  }
  if (value.items.empty()) diagnostics.Add(value.origin, "cases", "the list of cases is empty");
  for (std::size_t i = 0; i < value.items.size(); ++i) {
    cases.push_back(
        ReadOverrideSet(value.items[i], "cases[" + std::to_string(i) + "]", diagnostics));
  }
  return cases;
}

// Step 2: the top-level keys. The name defaults to the file name without .yaml.
SweepSpec ReadSweepSpec(const Node& root, const std::string& path, Diagnostics& diagnostics) {
  SweepSpec spec;
  spec.name = std::filesystem::path(path).stem().string();
  const std::vector<std::string_view> known = {"name", "scenario", "set",  "cases",
                                               "grid", "sample",   "seeds"};
  for (const Entry* entry : UniqueEntries(root, "", diagnostics)) {
    const Node& value = entry->value;
    if (entry->key == "name") {
      spec.name = ReadSweepName(value, diagnostics);
    } else if (entry->key == "scenario") {
      spec.scenario = ReadString(value, "scenario", diagnostics).value_or("");
      spec.scenario_origin = value.origin;
      if (spec.scenario->empty() && value.kind == Node::Kind::kScalar) {
        diagnostics.Add(value.origin, "scenario", "is empty; expected the base scenario file");
      }
    } else if (entry->key == "set") {
      spec.set = ReadOverrideSet(value, "set", diagnostics);
    } else if (entry->key == "cases") {
      spec.cases = ReadCases(value, diagnostics);
    } else if (entry->key == "grid") {
      spec.grid = ReadGrid(value, diagnostics);
    } else if (entry->key == "sample") {
      spec.sample = ReadSampleSection(value, diagnostics);
    } else if (entry->key == "seeds") {
      spec.seeds = ReadSeeds(value, diagnostics);
    } else {
      diagnostics.Add(entry->key_origin, entry->key, UnknownKeyMessage(entry->key, known));
    }
  }
  if (!spec.scenario) {
    diagnostics.Add(root.origin, "scenario",
                    "missing key 'scenario' (the base scenario file, relative to the sweep file)");
  }
  return spec;
}

// Step 3: a key is set in one place only: `set`, the cases (any number of them), the grid, or
// sample.draws.
void CheckKeysInOnePlace(const SweepSpec& spec, Diagnostics& diagnostics) {
  KeyPlaces places;
  for (const FixedOverride& o : spec.set) CheckSinglePlace(o.key, "set", places, true, diagnostics);
  for (const GridAxis& axis : spec.grid) {
    CheckSinglePlace(axis.key, "grid", places, true, diagnostics);
  }
  if (spec.sample) {
    for (const SampleDraw& draw : spec.sample->draws) {
      CheckSinglePlace(draw.key, "sample.draws", places, true, diagnostics);
    }
  }
  for (const auto& one_case : spec.cases) {
    for (const FixedOverride& o : one_case) {
      CheckSinglePlace(o.key, "cases", places, false, diagnostics);
    }
  }
}

// Step 4: the number of runs, before anything is expanded; more than kMaxSweepRuns is an error.
std::size_t CountRuns(const SweepSpec& spec, const Origin& at, Diagnostics& diagnostics) {
  std::size_t run_count = 1;
  std::vector<std::size_t> factors = {std::max<std::size_t>(1, spec.cases.size()),
                                      spec.SampleCount(),
                                      std::max<std::size_t>(1, spec.seeds.size())};
  for (const GridAxis& axis : spec.grid) factors.push_back(axis.values.size());
  for (const std::size_t f : factors) {
    if (run_count > kMaxSweepRuns / f) {
      diagnostics.Add(at, "", "the sweep has more than " + std::to_string(kMaxSweepRuns) + " runs");
      break;
    }
    run_count *= f;
  }
  return run_count;
}

// Step 5: the base scenario's tree, parsed once; an empty file is an error, as for `curesim run`.
// A file that cannot be read is reported at the sweep file's `scenario:`.
Node ParseBaseScenario(const std::string& scenario_path, const SweepSpec& spec,
                       Diagnostics& diagnostics) {
  std::string text;
  try {
    text = common::ReadInputFile(scenario_path, "scenario file");
  } catch (const InputError& e) {
    diagnostics.Add(
        spec.scenario_origin, "scenario",
        "= " + *spec.scenario + ": " + scenario_path + ": " + e.diagnostics().front().message);
    throw InputError(diagnostics.Sorted());
  }
  Diagnostics base_diagnostics(scenario_path);
  Node base = ParseDocument(text, TextSource{}, Origin{0, 1, 1}, base_diagnostics, "");
  if (base.kind != Node::Kind::kMapping && base.kind != Node::Kind::kNull &&
      base_diagnostics.empty()) {
    base_diagnostics.Add(base.origin, "", "expected a mapping of keys, got " + Describe(base));
  }
  if (base.kind == Node::Kind::kNull && base_diagnostics.empty()) {
    base_diagnostics.Add(Origin{0, 1, 1}, "", "scenario " + scenario_path + " is empty");
  }
  if (!base_diagnostics.empty()) throw InputError(base_diagnostics.Sorted());
  return base;
}

std::vector<std::string> DrawnKeys(const SweepSpec& spec) {
  std::vector<std::string> keys;
  if (spec.sample) {
    for (const SampleDraw& draw : spec.sample->draws) keys.push_back(draw.key.key);
  }
  return keys;
}

// The summary columns: set's keys, the cases' keys in first appearance, the grid's keys, the
// draws' keys.
std::vector<std::string> OverrideColumns(const SweepSpec& spec) {
  std::vector<std::string> columns;
  const auto add_column = [&](const std::string& key) {
    if (std::find(columns.begin(), columns.end(), key) == columns.end()) columns.push_back(key);
  };
  for (const FixedOverride& o : spec.set) add_column(o.key.key);
  for (const auto& one_case : spec.cases) {
    for (const FixedOverride& o : one_case) add_column(o.key.key);
  }
  for (const GridAxis& axis : spec.grid) add_column(axis.key.key);
  for (const std::string& key : DrawnKeys(spec)) add_column(key);
  return columns;
}

// The grid values of grid point `g`: the last axis varies fastest.
std::vector<std::size_t> GridIndex(const std::vector<GridAxis>& grid, std::size_t g) {
  std::vector<std::size_t> index(grid.size());
  for (std::size_t a = grid.size(), rest = g; a-- > 0;) {
    index[a] = rest % grid[a].values.size();
    rest /= grid[a].values.size();
  }
  return index;
}

// One run: the base tree with set, the case, the grid values, the sample's draws and the seed
// inserted, read and validated into `diagnostics`. A drawn value is a plain scalar at its
// distribution's position.
SweepRun ResolveRun(const Node& base, const SweepSpec& spec, const RunPoint& point,
                    Diagnostics& diagnostics) {
  Node tree = base;
  SweepRun run;
  const auto apply = [&](const OverrideKey& key, const Node& value, const std::string& text) {
    InsertOverride(key.parts, value, tree);
    run.overrides.push_back({key.key, text});
  };
  for (const FixedOverride& o : spec.set) apply(o.key, *o.value, o.text);
  if (!spec.cases.empty()) {
    for (const FixedOverride& o : spec.cases[point.case_index]) apply(o.key, *o.value, o.text);
  }
  for (std::size_t a = 0; a < spec.grid.size(); ++a) {
    const std::size_t i = point.grid_index[a];
    apply(spec.grid[a].key, *spec.grid[a].values[i], spec.grid[a].texts[i]);
  }
  if (spec.sample) {
    for (std::size_t k = 0; k < spec.sample->draws.size(); ++k) {
      const SampleDraw& draw = spec.sample->draws[k];
      Node value;
      value.kind = Node::Kind::kScalar;
      value.plain = true;
      value.text = spec.draw_texts[point.sample_index][k];
      value.origin = draw.origin;
      apply(draw.key, value, value.text);
    }
  }
  if (!spec.seeds.empty()) {
    const SeedValue& given = spec.seeds[point.seed_index];
    Node seed;
    seed.kind = Node::Kind::kScalar;
    seed.plain = true;
    seed.text = std::to_string(given.seed);
    seed.origin = given.origin;
    InsertOverride({{"seed", given.origin}}, std::move(seed), tree);
  }
  run.scenario = ReadScenarioTree(tree, diagnostics);
  run.seed = run.scenario.seed;
  return run;
}

// Where run `r` stands in cases x grid x samples x seeds (the order of sweep_file.hpp).
RunPoint PointOfRun(const SweepSpec& spec, std::size_t r) {
  RunPoint point;
  const std::size_t seed_count = std::max<std::size_t>(1, spec.seeds.size());
  point.seed_index = r % seed_count;
  r /= seed_count;
  point.sample_index = r % spec.SampleCount();
  r /= spec.SampleCount();
  std::size_t grid_count = 1;
  for (const GridAxis& axis : spec.grid) grid_count *= axis.values.size();
  point.grid_index = GridIndex(spec.grid, r % grid_count);
  point.case_index = r / grid_count;
  return point;
}

// Step 6: every run, in the order of sweep_file.hpp. Returns each distinct problem once.
std::vector<Diagnostic> ExpandRuns(const Node& base, const SweepSpec& spec, std::size_t run_count,
                                   Sweep& sweep) {
  std::vector<Origin> draw_origins;
  if (spec.sample) {
    for (const SampleDraw& draw : spec.sample->draws) draw_origins.push_back(draw.origin);
  }
  RunProblems problems(sweep.file, std::move(draw_origins));
  sweep.runs.reserve(run_count);
  for (std::size_t r = 0; r < run_count; ++r) {
    const RunPoint point = PointOfRun(spec, r);
    Diagnostics run_diagnostics = SweepDiagnostics(sweep.scenario_path, sweep.file);
    sweep.runs.push_back(ResolveRun(base, spec, point, run_diagnostics));
    problems.Add(r, point.sample_index, run_diagnostics.Sorted());
  }
  return problems.Take(run_count);
}

// Step 7: the base scenario's problems first, then the sweep file's, each in reading order.
[[noreturn]] void ThrowProblems(std::vector<Diagnostic> problems,
                                const std::string& scenario_path) {
  std::stable_sort(problems.begin(), problems.end(), [&](const Diagnostic& a, const Diagnostic& b) {
    const auto key = [&](const Diagnostic& d) {
      return std::tuple(d.line == 0, d.file != scenario_path, d.line, d.column);
    };
    return key(a) < key(b);
  });
  throw InputError(std::move(problems));
}

}  // namespace

Sweep LoadSweepFile(const std::string& path) {
  Diagnostics diagnostics = SweepDiagnostics(path, path);
  const Node root = ParseSweepDocument(path, diagnostics);
  SweepSpec spec = ReadSweepSpec(root, path, diagnostics);
  CheckKeysInOnePlace(spec, diagnostics);
  const std::size_t run_count = CountRuns(spec, root.origin, diagnostics);
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());
  if (spec.sample) spec.draw_texts = DrawTexts(*spec.sample, diagnostics);
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());

  Sweep sweep;
  sweep.file = path;
  sweep.name = spec.name;
  sweep.scenario_path = BaseScenarioPath(path, *spec.scenario);
  const Node base = ParseBaseScenario(sweep.scenario_path, spec, diagnostics);
  sweep.override_keys = OverrideColumns(spec);
  sweep.drawn_keys = DrawnKeys(spec);
  sweep.samples_per_point = spec.SampleCount();
  sweep.seeds_per_point = std::max<std::size_t>(1, spec.seeds.size());
  std::vector<Diagnostic> problems = ExpandRuns(base, spec, run_count, sweep);
  if (!problems.empty()) ThrowProblems(std::move(problems), sweep.scenario_path);
  return sweep;
}

}  // namespace curesim::config
