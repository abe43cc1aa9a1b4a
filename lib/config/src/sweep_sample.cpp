// The `sample:` section of a sweep file (sweep_sample.hpp).
#include "sweep_sample.hpp"

#include <cmath>
#include <limits>
#include <string_view>
#include <utility>

#include "curesim/common/text.hpp"
#include "curesim/config/sweep_file.hpp"
#include "reader.hpp"

namespace curesim::config {

namespace {

constexpr const char* kDistributionExamples =
    "{normal: {mean: M, std: S}}, {uniform: [LO, HI]} or {log_normal: {median: M, sigma: S}}";

// "unknown distribution; did you mean 'normal'?" or "...; expected one of: normal, ...".
std::string UnknownName(std::string_view what, std::string_view name,
                        const std::vector<std::string_view>& known) {
  const std::string message = UnknownKeyMessage(name, known);
  constexpr std::string_view kUnknownKey = "unknown key";
  return message.starts_with(kUnknownKey)
             ? "unknown " + std::string(what) + message.substr(kUnknownKey.size())
             : message;
}

struct NumberField {
  std::string_view name;
  Bounds bounds;
};

// `{NAME: number, NAME: number}`: both fields required, each within its bounds.
std::optional<std::pair<double, double>> ReadTwoFields(const Node& node, const std::string& path,
                                                       const NumberField (&fields)[2],
                                                       Diagnostics& diagnostics) {
  std::string shape = "{";
  shape.append(fields[0].name).append(": X, ").append(fields[1].name).append(": Y}");
  if (node.kind != Node::Kind::kMapping) {
    diagnostics.Add(node.origin, path, "expected " + shape + ", got " + Describe(node));
    return std::nullopt;
  }
  std::optional<double> values[2];
  bool given[2] = {false, false};
  bool valid = true;
  for (const Entry* entry : UniqueEntries(node, path, diagnostics)) {
    bool known = false;
    for (int f = 0; f < 2; ++f) {
      if (entry->key != fields[f].name) continue;
      known = given[f] = true;
      values[f] =
          ReadNumber(entry->value, JoinPath(path, entry->key), fields[f].bounds, diagnostics);
    }
    if (!known) {
      diagnostics.Add(entry->key_origin, JoinPath(path, entry->key),
                      UnknownKeyMessage(entry->key, {fields[0].name, fields[1].name}));
      valid = false;
    }
  }
  for (int f = 0; f < 2; ++f) {
    if (!given[f]) {
      diagnostics.Add(node.origin, path, "missing key '" + std::string(fields[f].name) + "'");
    }
  }
  if (!valid || !values[0] || !values[1]) return std::nullopt;
  return std::pair(*values[0], *values[1]);
}

// `[LO, HI]`: two finite numbers, LO < HI, HI - LO finite.
std::optional<UniformDistribution> ReadUniform(const Node& node, const std::string& path,
                                               Diagnostics& diagnostics) {
  if (node.kind != Node::Kind::kSequence || node.items.size() != 2) {
    const std::string got = node.kind == Node::Kind::kSequence
                                ? "a sequence of " + std::to_string(node.items.size())
                                : Describe(node);
    diagnostics.Add(node.origin, path, "expected [LO, HI], two numbers, got " + got);
    return std::nullopt;
  }
  const auto lo = ReadNumber(node.items[0], path + "[0]", Any(), diagnostics);
  const auto hi = ReadNumber(node.items[1], path + "[1]", Any(), diagnostics);
  if (!lo || !hi) return std::nullopt;
  const std::string text = "= [" + node.items[0].text + ", " + node.items[1].text + "]";
  if (!(*lo < *hi)) {
    diagnostics.Add(node.origin, path, text + " must have LO < HI");
    return std::nullopt;
  }
  if (!std::isfinite(*hi - *lo)) {
    diagnostics.Add(node.origin, path, text + ": HI - LO must be a finite number");
    return std::nullopt;
  }
  return UniformDistribution{*lo, *hi};
}

// One distribution: a mapping with exactly one of normal, uniform, log_normal.
std::optional<Distribution> ReadDistribution(const Node& node, const std::string& path,
                                             Diagnostics& diagnostics) {
  if (node.kind != Node::Kind::kMapping || node.entries.empty()) {
    diagnostics.Add(node.origin, path,
                    std::string("expected one distribution ") + kDistributionExamples + ", got " +
                        (node.kind == Node::Kind::kMapping ? "an empty mapping" : Describe(node)));
    return std::nullopt;
  }
  const std::vector<const Entry*> entries = UniqueEntries(node, path, diagnostics);
  if (entries.empty()) return std::nullopt;
  for (std::size_t e = 1; e < entries.size(); ++e) {
    diagnostics.Add(entries[e]->key_origin, path,
                    "exactly one distribution per key; '" + entries[e]->key +
                        "' is a second one after '" + entries[0]->key + "'");
  }
  if (entries.size() > 1) return std::nullopt;
  const Entry& entry = *entries[0];
  const std::string sub_path = JoinPath(path, entry.key);
  if (entry.key == "normal") {
    const auto fields =
        ReadTwoFields(entry.value, sub_path, {{"mean", Any()}, {"std", Positive()}}, diagnostics);
    if (fields) return NormalDistribution{fields->first, fields->second};
  } else if (entry.key == "log_normal") {
    const auto fields = ReadTwoFields(entry.value, sub_path,
                                      {{"median", Positive()}, {"sigma", Positive()}}, diagnostics);
    if (fields) return LogNormalDistribution{fields->first, fields->second};
  } else if (entry.key == "uniform") {
    if (const auto uniform = ReadUniform(entry.value, sub_path, diagnostics)) return *uniform;
  } else {
    diagnostics.Add(entry.key_origin, sub_path,
                    UnknownName("distribution", entry.key, {"normal", "uniform", "log_normal"}));
  }
  return std::nullopt;
}

// `draws:` dotted key -> distribution, at least one.
std::vector<SampleDraw> ReadDraws(const Node& node, Diagnostics& diagnostics) {
  std::vector<SampleDraw> draws;
  if (node.kind != Node::Kind::kMapping || node.entries.empty()) {
    diagnostics.Add(node.origin, "sample.draws",
                    "expected a mapping of dotted keys to distributions, e.g. "
                    "{material.enthalpy: {normal: {mean: 8.0e4, std: 4.0e3}}}, got " +
                        (node.kind == Node::Kind::kMapping ? "an empty mapping" : Describe(node)));
    return draws;
  }
  for (const Entry* entry : UniqueEntries(node, "sample.draws", diagnostics)) {
    auto key = ReadOverrideKey(*entry, "sample.draws", diagnostics);
    auto distribution =
        ReadDistribution(entry->value, JoinPath("sample.draws", entry->key), diagnostics);
    if (key && distribution) draws.push_back({std::move(*key), *distribution, entry->value.origin});
  }
  return draws;
}

std::optional<SamplingMethod> ReadMethod(const Node& node, Diagnostics& diagnostics) {
  if (node.kind == Node::Kind::kScalar) {
    if (node.text == "random") return SamplingMethod::kRandom;
    if (node.text == "latin_hypercube") return SamplingMethod::kLatinHypercube;
  }
  diagnostics.Add(node.origin, "sample.method",
                  node.kind == Node::Kind::kScalar
                      ? "= " + node.text + " must be one of: random, latin_hypercube"
                      : "expected one of: random, latin_hypercube, got " + Describe(node));
  return std::nullopt;
}

}  // namespace

std::optional<SampleSection> ReadSampleSection(const Node& node, Diagnostics& diagnostics) {
  if (node.kind == Node::Kind::kNull) return std::nullopt;
  if (node.kind != Node::Kind::kMapping) {
    diagnostics.Add(
        node.origin, "sample",
        "expected a mapping with count, seed, draws and optionally method, got " + Describe(node));
    return std::nullopt;
  }
  SampleSection section;
  bool has_count = false;
  bool has_seed = false;
  bool has_draws = false;
  for (const Entry* entry : UniqueEntries(node, "sample", diagnostics)) {
    const Node& value = entry->value;
    if (entry->key == "count") {
      has_count = true;
      const auto count = ReadInteger(value, "sample.count", 1,
                                     static_cast<std::int64_t>(kMaxSweepRuns), diagnostics);
      if (count) section.count = static_cast<std::size_t>(*count);
    } else if (entry->key == "seed") {
      has_seed = true;
      const auto seed = ReadInteger(value, "sample.seed", 0,
                                    std::numeric_limits<std::int64_t>::max(), diagnostics);
      if (seed) section.seed = static_cast<std::uint64_t>(*seed);
    } else if (entry->key == "method") {
      if (const auto method = ReadMethod(value, diagnostics)) section.method = *method;
    } else if (entry->key == "draws") {
      has_draws = true;
      section.draws = ReadDraws(value, diagnostics);
    } else {
      diagnostics.Add(entry->key_origin, JoinPath("sample", entry->key),
                      UnknownKeyMessage(entry->key, {"count", "seed", "method", "draws"}));
    }
  }
  if (!has_count) {
    diagnostics.Add(node.origin, "sample", "missing key 'count' (the number of samples)");
  }
  if (!has_seed) {
    diagnostics.Add(node.origin, "sample",
                    "missing key 'seed' (of the draws, which depend only on the sweep file)");
  }
  if (!has_draws) {
    diagnostics.Add(node.origin, "sample", "missing key 'draws' (dotted key -> distribution)");
  }
  return section;
}

std::vector<std::vector<std::string>> DrawTexts(const SampleSection& section,
                                                Diagnostics& diagnostics) {
  std::vector<ParameterDraw> draws;
  for (const SampleDraw& draw : section.draws) draws.push_back({draw.key.key, draw.distribution});
  const auto values = DrawParameters(draws, section.count, section.seed, section.method);
  std::vector<std::vector<std::string>> texts(section.count,
                                              std::vector<std::string>(draws.size()));
  std::vector<bool> reported(draws.size(), false);
  for (std::size_t i = 0; i < section.count; ++i) {
    for (std::size_t k = 0; k < draws.size(); ++k) {
      const double value = values[i][k];
      texts[i][k] = common::ShortestText(value);
      if (std::isfinite(value) || reported[k]) continue;
      reported[k] = true;
      diagnostics.Add(section.draws[k].origin, JoinPath("sample.draws", draws[k].key),
                      "the draw of sample " + std::to_string(i) + " is " + texts[i][k] +
                          ": the distribution is too wide for a double");
    }
  }
  return texts;
}

}  // namespace curesim::config
