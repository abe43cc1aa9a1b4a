// Size and write time of the run file of each shipped scenario, at each output level and with each
// storage choice measured in docs/output.md: deflate levels, shuffle, chunk shapes, float32 frames.
//
// Each scenario is run once (its default seed, N = 140); then its file is written `repeats` times
// per variant, the variants taking turns round by round so that a drift of the shared machine
// touches them all alike. The time is io::WriteRunFile's whole call (HDF5 building the file in
// memory, then write, fsync and rename) into a directory on tmpfs (/dev/shm), so that the disk's
// latency does not hide the encoding; the figure is the median over the repeats. The size is the
// file's bytes, the same at every repeat. The process sets up its heap as curesim does
// (common::SetUpHeap), so that a write faults in as few pages as in a run.
//
//   curesim_run_file_write_bench [repeats=15] [--variant NAME] [SCENARIO.yaml ...]
//
// --variant NAME writes only that variant (for `valgrind --tool=callgrind
// --toggle-collect='curesim::io::WriteRunFile*'`, whose instruction counts do not vary with the
// machine's load). The scenarios default to the three of scenarios/.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "curesim/common/heap.hpp"
#include "curesim/config/load.hpp"
#include "curesim/config/scenario.hpp"
#include "curesim/io/run_file.hpp"
#include "curesim/runner/run_scenario.hpp"
#include "percentile.hpp"

namespace {

namespace config = curesim::config;
namespace io = curesim::io;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using curesim::bench::Percentile;

struct Variant {
  const char* name;
  config::OutputLevel level;
  config::FramePrecision frames;
  io::StorageOptions storage;
};

constexpr auto kFull = config::OutputLevel::kFull;
constexpr auto kF64 = config::FramePrecision::kFloat64;
constexpr auto kF32 = config::FramePrecision::kFloat32;
constexpr std::size_t kWhole = std::numeric_limits<std::size_t>::max();

// The defaults (io::StorageOptions{}) and one change of them each; `previous` is the storage
// before the defaults were chosen from these figures (deflate 4, chunks of 16384 values cut at
// 117 rows for N = 140, small datasets chunked too).
std::vector<Variant> Variants() {
  const io::StorageOptions defaults;
  const auto with = [&](auto change) {
    io::StorageOptions s = defaults;
    change(s);
    return s;
  };
  const auto deflate = [&](unsigned level) {
    return with([&](io::StorageOptions& s) { s.deflate_level = level; });
  };
  const auto rows = [&](std::size_t n) {
    return with([&](io::StorageOptions& s) { s.chunk_rows = n; });
  };
  const io::StorageOptions previous = with([](io::StorageOptions& s) {
    s.deflate_level = 4;
    s.chunk_rows = 117;
    s.contiguous_max_bytes = 0;
  });
  const io::StorageOptions chunked_small =
      with([](io::StorageOptions& s) { s.contiguous_max_bytes = 0; });
  return {
      {"previous", kFull, kF64, previous},
      {"default", kFull, kF64, defaults},
      {"deflate0", kFull, kF64, deflate(0)},
      {"deflate1", kFull, kF64, deflate(1)},
      {"deflate4", kFull, kF64, deflate(4)},
      {"deflate6", kFull, kF64, deflate(6)},
      {"deflate9", kFull, kF64, deflate(9)},
      {"noshuffle", kFull, kF64, with([](io::StorageOptions& s) { s.shuffle = false; })},
      {"rows1", kFull, kF64, rows(1)},
      {"rows64", kFull, kF64, rows(64)},
      {"rows117", kFull, kF64, rows(117)},
      {"whole", kFull, kF64, rows(kWhole)},
      {"small-chunked", kFull, kF64, chunked_small},
      {"float32", kFull, kF32, defaults},
      {"final-previous", config::OutputLevel::kFinal, kF64, previous},
      {"final", config::OutputLevel::kFinal, kF64, defaults},
      {"final-float32", config::OutputLevel::kFinal, kF32, defaults},
      {"metrics", config::OutputLevel::kMetrics, kF64, defaults},
  };
}

fs::path ScratchDirectory() {
  const fs::path shm = "/dev/shm";
  std::error_code error;
  const fs::path base = fs::is_directory(shm, error) ? shm : fs::temp_directory_path();
  const fs::path dir = base / ("curesim-write-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

}  // namespace

int main(int argc, char** argv) {
  curesim::common::SetUpHeap();  // curesim's heap, so that the writes are timed as a run's
  int repeats = 15;
  std::string only;
  std::vector<std::string> scenarios;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--variant" && i + 1 < argc) {
      only = argv[++i];
    } else if (arg.ends_with(".yaml")) {
      scenarios.push_back(arg);
    } else {
      repeats = std::max(1, std::atoi(arg.c_str()));
    }
  }
  if (scenarios.empty()) {
    for (const char* name : {"uniform-low", "uniform-high", "uneven"}) {
      scenarios.push_back(std::string(CURESIM_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
    }
  }
  std::vector<Variant> variants;
  for (const Variant& v : Variants()) {
    if (only.empty() || only == v.name) variants.push_back(v);
  }
  if (variants.empty()) {
    std::fprintf(stderr, "no variant named %s\n", only.c_str());
    return 2;
  }

  const fs::path dir = ScratchDirectory();
  std::printf("io::WriteRunFile into %s, median of %d writes per variant\n", dir.c_str(), repeats);
  std::printf("| scenario | K x N | variant | bytes | write ms |\n|---|---|---|---|---|\n");
  for (const std::string& file : scenarios) {
    const config::Scenario scenario = config::LoadScenarioFile(file);
    const curesim::runner::ScenarioRun run = curesim::runner::RunScenario(scenario);
    const std::map<std::string, double> metrics = run.metrics.Named();
    const std::string yaml = config::ScenarioToYaml(scenario);
    io::Provenance provenance;
    provenance.command_line = "curesim_run_file_write_bench";
    provenance.seed = scenario.seed;

    std::vector<std::vector<double>> ms(variants.size());
    std::vector<std::uintmax_t> bytes(variants.size(), 0);
    for (int r = 0; r < repeats; ++r) {
      for (std::size_t v = 0; v < variants.size(); ++v) {
        const Variant& variant = variants[v];
        const std::string path = (dir / (std::string(variant.name) + ".h5")).string();
        const io::RunFileContent content{run.history,   metrics,        yaml,           provenance,
                                         variant.level, variant.frames, variant.storage};
        const auto start = Clock::now();
        io::WriteRunFile(path, content);
        ms[v].push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
        bytes[v] = fs::file_size(path);
      }
    }
    for (std::size_t v = 0; v < variants.size(); ++v) {
      std::printf("| %s | %zu x %zu | %s | %ju | %.2f |\n", fs::path(file).stem().c_str(),
                  run.history.steps(), run.history.cells(), variants[v].name, bytes[v],
                  Percentile(ms[v], 0.5));
    }
  }
  fs::remove_all(dir);
  return 0;
}
