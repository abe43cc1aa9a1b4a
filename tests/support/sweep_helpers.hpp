#pragma once
// Helpers for the sweep tests: a small, fast base scenario, the errors of loading a sweep file, an
// exact comparison of two run files (every dataset and attribute except wall-clock timing and the
// time and host of creation), and a summary.csv with its timing columns blanked.
#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "curesim/common/errors.hpp"
#include "curesim/config/sweep_file.hpp"
#include "support/command.hpp"
#include "support/hdf5_reader.hpp"

namespace curesim::testing {

// A scenario of a few milliseconds: 40 cells, 1 s, an open-loop scan at `velocity` (m/s), which
// must be within the actuator's limits of every run made from it.
inline std::filesystem::path WriteSmallBase(const std::filesystem::path& dir,
                                            const std::string& velocity = "0.2") {
  const auto path = dir / "base.yaml";
  WriteFile(path,
            "name: base\n"
            "seed: 1\n"
            "time: {t_end: 1.0}\n"
            "target: {cells: 40}\n"
            "controller: {type: open_loop, velocity: " +
                velocity +
                ", power: 300}\n"
                "estimator: {type: perfect}\n");
  return path;
}

// The text of the InputError that loading `text` as the sweep file `file` throws ("" when it
// loads).
inline std::string SweepErrors(const std::filesystem::path& file, const std::string& text) {
  WriteFile(file, text);
  try {
    config::LoadSweepFile(file.string());
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "";
}

inline bool IsTiming(const std::string& name) {
  return name == "/controller/solve_time" || name.starts_with("solve_time");
}

// "" when `a` and `b` hold the same datasets with the same values (bit for bit, NaN included),
// the same /input/scenario and the same attributes, apart from the wall-clock solve times and
// the provenance of creation (`created`, `host`, and `command_line` unless `with_command_line`).
inline std::string RunFileDifferences(const std::string& a, const std::string& b,
                                      bool with_command_line = true) {
  std::ostringstream out;
  const support::H5Reader ra(a);
  const support::H5Reader rb(b);
  const auto datasets = ra.ListDatasets();
  if (datasets != rb.ListDatasets()) out << "different dataset lists; ";
  for (const std::string& path : datasets) {
    if (path == "/input/scenario") {
      if (ra.ReadStringDataset(path) != rb.ReadStringDataset(path)) out << path << " differs; ";
      continue;
    }
    if (IsTiming(path) || !rb.Exists(path)) continue;
    const auto va = ra.ReadDoubles(path);
    const auto vb = rb.ReadDoubles(path);
    const bool same = va.shape == vb.shape && va.values.size() == vb.values.size() &&
                      std::equal(va.values.begin(), va.values.end(), vb.values.begin(),
                                 [](double x, double y) { return x == y || (x != x && y != y); });
    if (!same) out << path << " differs; ";
  }
  for (const std::string& name : ra.AttributeNames("/metrics")) {
    if (IsTiming(name)) continue;
    if (ra.ReadDoubleAttribute("/metrics", name) != rb.ReadDoubleAttribute("/metrics", name)) {
      out << "/metrics@" << name << " differs; ";
    }
  }
  std::set<std::string> skip = {"created", "host", "seed"};
  if (!with_command_line) skip.insert("command_line");
  for (const std::string& name : ra.AttributeNames("/")) {
    if (skip.count(name) > 0) continue;
    if (ra.ReadStringAttribute("/", name) != rb.ReadStringAttribute("/", name)) {
      out << "/@" << name << " differs; ";
    }
  }
  if (ra.ReadInt64Attribute("/", "seed") != rb.ReadInt64Attribute("/", "seed")) out << "seed; ";
  return out.str();
}

// summary.csv with the cells of the wall-clock timing columns emptied (quoted fields with commas
// are kept whole).
inline std::string CsvWithoutTiming(const std::string& csv) {
  const auto split = [](const std::string& line) {
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (const char c : line) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) {
        fields.emplace_back();
      } else {
        fields.back() += c;
      }
    }
    return fields;
  };
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  const auto header = split(line);
  std::string out = line + "\n";
  while (std::getline(lines, line)) {
    auto fields = split(line);
    for (std::size_t i = 0; i < fields.size() && i < header.size(); ++i) {
      if (IsTiming(header[i])) fields[i].clear();
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (i > 0) out += ',';
      out += fields[i];
    }
    out += "\n";
  }
  return out;
}

}  // namespace curesim::testing
