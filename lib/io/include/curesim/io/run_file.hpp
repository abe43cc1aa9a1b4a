#pragma once
// The HDF5 output file of one run (layout: run_file_layout.hpp, also in docs/interfaces.md).
// Written to a temporary file in the destination directory and renamed when complete, so a reader
// never sees a partial file at the requested path. Object timestamps are off: two identical runs
// write identical datasets.

#include <cstdint>
#include <map>
#include <string>

#include "curesim/loop/run_history.hpp"

namespace curesim::io {

struct Provenance {
  std::string command_line;
  std::string created;  // ISO 8601 UTC
  std::string host;
  std::int64_t seed = 0;
  std::string status = "complete";
};

struct RunFileContent {
  const loop::RunHistory& history;
  const std::map<std::string, double>& metrics;
  const std::string& resolved_scenario_yaml;
  const Provenance& provenance;
};

// Writes `path` atomically; throws std::runtime_error naming the path on any HDF5 failure (and
// leaves nothing at `path`). Creates the parent directory if missing. Safe to call from several
// threads: calls are serialised on one process-wide mutex (HDF5 is not assumed thread-safe).
void WriteRunFile(const std::string& path, const RunFileContent& content);

}  // namespace curesim::io
