#pragma once
// The HDF5 output file of one run (layout: run_file_layout.hpp, also in docs/interfaces.md).
// Written to a temporary file in the destination directory and renamed when complete, so a reader
// never sees a partial file at the requested path. Object timestamps are off: two identical runs
// write identical datasets.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "curesim/config/scenario.hpp"
#include "curesim/loop/run_history.hpp"

namespace curesim::io {

struct Provenance {
  std::string command_line;
  std::string created;  // ISO 8601 UTC
  std::string host;
  std::int64_t seed = 0;
  std::string status = "complete";
};

// How the numeric datasets are stored. Runs take the defaults, chosen from the measurements of
// docs/output.md; the other values are there for those measurements
// (bench/run_file_write_bench.cpp). Every choice is a standard HDF5 filter or layout, readable by
// any HDF5 reader (h5py, xarray) without plugins.
struct StorageOptions {
  unsigned deflate_level = 1;  // 0..9; 0 writes neither deflate nor shuffle
  bool shuffle = true;         // byte shuffle before deflate
  // Rows (control steps) per chunk of a (time, x) dataset, whole rows of N cells. 0: at most
  // 16384 values and 1024 cells per chunk, the rest along time, each dimension cut into chunks
  // of equal extent (so that the last is not mostly padding).
  std::size_t chunk_rows = 0;
  // Datasets of at most this many bytes are contiguous and unfiltered: the index of a chunked
  // dataset (a B-tree node of about 2 KiB) costs more than deflate saves on them.
  std::size_t contiguous_max_bytes = 4096;
};

struct RunFileContent {
  const loop::RunHistory& history;
  const std::map<std::string, double>& metrics;
  const std::string& resolved_scenario_yaml;
  const Provenance& provenance;
  config::OutputLevel level = config::OutputLevel::kFull;  // which items (run_file_layout.hpp)
  config::FramePrecision frames = config::FramePrecision::kFloat64;
  StorageOptions storage = {};
};

// Writes `path` atomically, the items of `content.level` only; throws std::runtime_error naming
// the path on any HDF5 failure (and leaves nothing at `path`). Creates the parent directory if
// missing. Safe to call from several threads: calls are serialised on one process-wide mutex (HDF5
// is not assumed thread-safe).
void WriteRunFile(const std::string& path, const RunFileContent& content);

}  // namespace curesim::io
