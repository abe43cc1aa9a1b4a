// Tests of the run's HDF5 output file (docs/interfaces.md, "Output file (HDF5)"): a hand-built
// history written and read back through the HDF5 C API, value by value; the atomic write and its
// failure modes; reproducibility down to the byte.

#include "curesim/io/run_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "curesim/common/temporary_files.hpp"
#include "curesim/io/run_file_layout.hpp"
#include "curesim/version.hpp"
#include "support/hdf5_reader.hpp"
#include "support/tmpfs_mount.hpp"

namespace curesim::io {
namespace {

namespace fs = std::filesystem;
using curesim::support::H5Reader;

constexpr std::size_t kSteps = 5;
constexpr std::size_t kCells = 7;

// Row-major K x N values, distinct in every entry and between datasets (offset).
std::vector<double> Frames(std::size_t k, std::size_t n, double offset) {
  std::vector<double> v(k * n);
  for (std::size_t i = 0; i < k; ++i) {
    for (std::size_t j = 0; j < n; ++j) v[i * n + j] = offset + 10.0 * i + 0.125 * j;
  }
  return v;
}

std::vector<double> Series(std::size_t k, double offset, double step) {
  std::vector<double> v(k);
  for (std::size_t i = 0; i < k; ++i) v[i] = offset + step * i;
  return v;
}

loop::RunHistory MakeHistory(std::size_t k = kSteps, std::size_t n = kCells) {
  loop::RunHistory h;
  h.x.resize(static_cast<Eigen::Index>(n));
  h.absorption.resize(static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < n; ++j) {
    h.x[static_cast<Eigen::Index>(j)] = 0.01 * (j + 0.5);
    h.absorption[static_cast<Eigen::Index>(j)] = 1.0 - 0.0625 * j;
  }
  h.time = Series(k, 0.0, 0.05);
  h.position = Series(k, 0.2, 0.01);
  h.velocity = Series(k, 0.1, 0.001);
  h.power = Series(k, 300.0, -2.5);
  h.plant_cure = Frames(k, n, 0.5);
  h.plant_temperature = Frames(k, n, 300.0);
  h.sensor_temperature = Frames(k, n, 301.0);
  h.estimate_cure = Frames(k, n, 0.25);
  h.estimate_absorption = Frames(k, n, 0.75);
  h.estimate_cure_std = Frames(k, n, 0.001);
  h.estimate_absorption_std = Frames(k, n, 0.002);
  h.estimate_thermal_gain = Series(k, 6.7, 0.01);
  h.estimate_thermal_gain_std = Series(k, 0.6, -0.1);
  h.solve_time = Series(k, 1e-3, 1e-4);
  h.solver_cost = Series(k, 42.0, -0.5);
  for (std::size_t i = 0; i < k; ++i) {
    h.solver_status.push_back(static_cast<int>(i % 3) - 1);  // -1, 0, 1, ...: signed
    h.solver_iterations.push_back(static_cast<int>(7 * i + 3));
  }
  h.energy_j = 12.5;
  return h;
}

std::vector<double> ToVector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

template <typename T>
std::vector<double> ToDoubles(const std::vector<T>& v) {
  return {v.begin(), v.end()};
}

struct ExpectedDataset {
  std::string path;
  std::vector<hsize_t> shape;
  std::vector<double> values;
  std::string units;
  std::vector<std::string> scales;  // per dimension
};

std::vector<ExpectedDataset> ExpectedNumericDatasets(const loop::RunHistory& h) {
  const hsize_t k = h.steps();
  const hsize_t n = h.cells();
  const std::vector<std::string> kn{"/time", "/x"};
  const std::vector<std::string> ko{"/time"};
  return {
      {"/x", {n}, ToVector(h.x), "m", {}},
      {"/time", {k}, h.time, "s", {}},
      {"/plant/cure", {k, n}, h.plant_cure, "1", kn},
      {"/plant/temperature", {k, n}, h.plant_temperature, "K", kn},
      {"/plant/absorption", {n}, ToVector(h.absorption), "1", {"/x"}},
      {"/sensor/temperature", {k, n}, h.sensor_temperature, "K", kn},
      {"/estimate/cure", {k, n}, h.estimate_cure, "1", kn},
      {"/estimate/absorption", {k, n}, h.estimate_absorption, "1", kn},
      {"/estimate/cure_std", {k, n}, h.estimate_cure_std, "1", kn},
      {"/estimate/absorption_std", {k, n}, h.estimate_absorption_std, "1", kn},
      {"/estimate/thermal_gain", {k}, h.estimate_thermal_gain, "K", ko},
      {"/estimate/thermal_gain_std", {k}, h.estimate_thermal_gain_std, "K", ko},
      {"/actuator/position", {k}, h.position, "m", ko},
      {"/actuator/velocity", {k}, h.velocity, "m/s", ko},
      {"/actuator/power", {k}, h.power, "W", ko},
      {"/controller/solve_time", {k}, h.solve_time, "s", ko},
      {"/controller/status", {k}, ToDoubles(h.solver_status), "1", ko},
      {"/controller/iterations", {k}, ToDoubles(h.solver_iterations), "1", ko},
      {"/controller/cost", {k}, h.solver_cost, "1", ko},
  };
}

const std::map<std::string, double> kMetrics{
    {"cure_rmse", 0.0123}, {"cure_max_error", 0.25}, {"energy_j", 1234.5}, {"overheat_k", -0.0}};

// Multi-line YAML with non-ASCII text, to check the UTF-8 round trip.
const std::string kScenario =
    "name: uneven # \xce\xb7(x) dips to 0.6\n"
    "seed: 1\n"
    "time: {t_end: 12.0, plant_dt: 0.01, control_dt: 0.05}\n";

Provenance MakeProvenance() {
  Provenance p;
  p.command_line = "curesim run scenarios/uneven.yaml -o results/uneven.h5 --seed 7";
  p.created = "2024-05-01T12:00:00Z";
  p.host = "build-host";
  p.seed = 7;
  p.status = "complete";
  return p;
}

void Write(const std::string& path, const loop::RunHistory& history,
           const std::map<std::string, double>& metrics = kMetrics,
           const Provenance& provenance = MakeProvenance()) {
  WriteRunFile(path, RunFileContent{history, metrics, kScenario, provenance});
}

void WriteAt(const std::string& path, const loop::RunHistory& history, config::OutputLevel level,
             config::FramePrecision frames = config::FramePrecision::kFloat64,
             const StorageOptions& storage = {}) {
  const Provenance provenance = MakeProvenance();
  WriteRunFile(path,
               RunFileContent{history, kMetrics, kScenario, provenance, level, frames, storage});
}

std::vector<char> FileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> DirectoryEntries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

class RunFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("curesim_run_file_test-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  // CURESIM_KEEP_TEST_FILES=1 keeps the files for inspection (h5dump, scripts/check_layout.py).
  void TearDown() override {
    if (std::getenv("CURESIM_KEEP_TEST_FILES") != nullptr) {
      std::cout << "kept " << dir_.string() << "\n";
      return;
    }
    std::error_code ignored;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ignored);
    fs::remove_all(dir_, ignored);
  }
  std::string PathOf(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

TEST_F(RunFile, WritesEveryDatasetWithShapeValuesAndUnits) {
  const loop::RunHistory history = MakeHistory();
  const std::string path = PathOf("run.h5");
  Write(path, history);

  const H5Reader file(path);
  std::vector<std::string> expected_paths{"/input/scenario"};
  for (const ExpectedDataset& expected : ExpectedNumericDatasets(history)) {
    SCOPED_TRACE(expected.path);
    expected_paths.push_back(expected.path);
    const support::DatasetValues read = file.ReadDoubles(expected.path);
    EXPECT_EQ(read.shape, expected.shape);
    EXPECT_EQ(read.values, expected.values);  // exact: doubles and int32 round-trip exactly
    EXPECT_EQ(file.ReadStringAttribute(expected.path, "units"), expected.units);
  }
  EXPECT_EQ(file.ReadStringAttribute("/input/scenario", "units"), "");
  std::sort(expected_paths.begin(), expected_paths.end());
  EXPECT_EQ(file.ListDatasets(), expected_paths);  // and nothing else
}

TEST_F(RunFile, StoresFloatsAsFloat64AndSolverCountersAsInt32) {
  const std::string path = PathOf("run.h5");
  Write(path, MakeHistory());
  const H5Reader file(path);
  for (const ExpectedDataset& expected : ExpectedNumericDatasets(MakeHistory())) {
    SCOPED_TRACE(expected.path);
    const auto type = file.DatasetType(expected.path);
    const bool is_counter =
        expected.path == "/controller/status" || expected.path == "/controller/iterations";
    EXPECT_EQ(type.type_class, is_counter ? H5T_INTEGER : H5T_FLOAT);
    EXPECT_EQ(type.size, is_counter ? 4u : 8u);
    if (is_counter) {
      EXPECT_EQ(type.sign, H5T_SGN_2);
    }
  }
}

TEST_F(RunFile, AttachesTimeAndXAsDimensionScalesTimeFirst) {
  const loop::RunHistory history = MakeHistory();
  const std::string path = PathOf("run.h5");
  Write(path, history);
  const H5Reader file(path);

  EXPECT_TRUE(file.IsScale("/x"));
  EXPECT_TRUE(file.IsScale("/time"));
  EXPECT_EQ(file.ScaleName("/x"), "x");
  EXPECT_EQ(file.ScaleName("/time"), "time");
  for (const ExpectedDataset& expected : ExpectedNumericDatasets(history)) {
    if (expected.scales.empty()) continue;
    SCOPED_TRACE(expected.path);
    EXPECT_FALSE(file.IsScale(expected.path));
    ASSERT_EQ(expected.scales.size(), expected.shape.size());
    for (unsigned d = 0; d < expected.scales.size(); ++d) {
      EXPECT_EQ(file.ScaleCount(expected.path, d), 1);
      EXPECT_TRUE(file.IsAttached(expected.path, expected.scales[d], d));
      const std::string other = expected.scales[d] == "/x" ? "/time" : "/x";
      EXPECT_FALSE(file.IsAttached(expected.path, other, d));
    }
  }
}

TEST_F(RunFile, WritesProvenanceAsRootAttributes) {
  const std::string path = PathOf("run.h5");
  Provenance provenance = MakeProvenance();
  provenance.status = "stopped: non-finite temperature at step 3";
  provenance.seed = -9007199254740993;  // not representable as a double: must be int64
  Write(path, MakeHistory(), kMetrics, provenance);
  const H5Reader file(path);

  EXPECT_EQ(file.ReadStringAttribute("/", "software"), std::string(kSoftwareName));
  EXPECT_EQ(file.ReadStringAttribute("/", "software"), "curesim");
  EXPECT_EQ(file.ReadStringAttribute("/", "software_version"), std::string(kSoftwareVersion));
  EXPECT_EQ(file.ReadStringAttribute("/", "git_commit"), std::string(kGitCommit));
  EXPECT_EQ(file.ReadStringAttribute("/", "created"), provenance.created);
  EXPECT_EQ(file.ReadStringAttribute("/", "host"), provenance.host);
  EXPECT_EQ(file.ReadStringAttribute("/", "command_line"), provenance.command_line);
  EXPECT_EQ(file.ReadStringAttribute("/", "status"), provenance.status);
  EXPECT_EQ(file.ReadInt64Attribute("/", "seed"), provenance.seed);

  EXPECT_EQ(file.ReadStringAttribute("/", "output_level"), "full");

  std::vector<std::string> expected{"command_line", "created",          "git_commit",
                                    "host",         "output_level",     "seed",
                                    "software",     "software_version", "status"};
  EXPECT_EQ(file.AttributeNames("/"), expected);
}

TEST_F(RunFile, WritesMetricsAsDoubleAttributesOfMetricsGroup) {
  const std::string path = PathOf("run.h5");
  Write(path, MakeHistory());
  const H5Reader file(path);

  std::vector<std::string> names;
  for (const auto& [name, value] : kMetrics) {
    names.push_back(name);
    EXPECT_EQ(file.ReadDoubleAttribute("/metrics", name), value) << name;
  }
  EXPECT_EQ(file.AttributeNames("/metrics"), names);
}

TEST_F(RunFile, StoresResolvedScenarioAsScalarUtf8String) {
  const std::string path = PathOf("run.h5");
  Write(path, MakeHistory());
  const H5Reader file(path);
  EXPECT_EQ(file.ReadStringDataset("/input/scenario"), kScenario);
  const support::H5Id dataset = file.OpenDataset("/input/scenario");
  const support::H5Id space(H5Dget_space(dataset.get()), H5Sclose, "dataspace");
  EXPECT_EQ(H5Sget_simple_extent_type(space.get()), H5S_SCALAR);
}

TEST_F(RunFile, ChunksShufflesAndDeflatesDatasetsAbove4KiBAndStoresSmallerOnesContiguous) {
  // 100 steps of 20 cells: 16000 bytes per (time, x) dataset, 800 per (time) one, 160 per (x).
  const loop::RunHistory history = MakeHistory(100, 20);
  const std::string path = PathOf("run.h5");
  Write(path, history);
  const H5Reader file(path);
  for (const ExpectedDataset& expected : ExpectedNumericDatasets(history)) {
    SCOPED_TRACE(expected.path);
    const auto storage = file.DatasetStorage(expected.path);
    if (expected.shape.size() == 2) {
      EXPECT_EQ(storage.chunk, expected.shape);  // 2000 values: one chunk holds them
      EXPECT_EQ(storage.filters,
                (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE}));
      EXPECT_EQ(storage.deflate_level, std::vector<unsigned>{1});
    } else {
      EXPECT_TRUE(storage.chunk.empty());  // contiguous
      EXPECT_TRUE(storage.filters.empty());
    }
    EXPECT_EQ(file.ReadDoubles(expected.path).values, expected.values);
  }
}

TEST_F(RunFile, ChunksCutTimeIntoEqualPartsSoTheLastIsNotMostlyPadding) {
  // 16384 values of 140 cells are 117 rows: 133 steps make two chunks of 67 rows, not 117 + 16.
  const loop::RunHistory history = MakeHistory(133, 140);
  const std::string path = PathOf("run.h5");
  Write(path, history);
  const H5Reader file(path);
  EXPECT_EQ(file.DatasetStorage("/plant/cure").chunk, (std::vector<hsize_t>{67, 140}));
  EXPECT_TRUE(file.DatasetStorage("/actuator/power").chunk.empty());  // 1064 bytes: contiguous
  EXPECT_EQ(file.ReadDoubles("/plant/cure").values, history.plant_cure);
}

TEST_F(RunFile, StorageOptionsSetTheFiltersAndTheChunkRows) {
  const loop::RunHistory history = MakeHistory(40, kCells);
  StorageOptions storage;
  storage.deflate_level = 0;
  storage.chunk_rows = 8;
  storage.contiguous_max_bytes = 0;
  const std::string plain = PathOf("plain.h5");
  WriteAt(plain, history, config::OutputLevel::kFull, config::FramePrecision::kFloat64, storage);
  storage.deflate_level = 9;
  storage.shuffle = false;
  storage.chunk_rows = 1;
  const std::string rows = PathOf("rows.h5");
  WriteAt(rows, history, config::OutputLevel::kFull, config::FramePrecision::kFloat64, storage);

  const H5Reader a(plain);
  const H5Reader b(rows);
  EXPECT_EQ(a.DatasetStorage("/plant/cure").chunk, (std::vector<hsize_t>{8, kCells}));
  EXPECT_TRUE(a.DatasetStorage("/plant/cure").filters.empty());
  EXPECT_EQ(b.DatasetStorage("/plant/cure").chunk, (std::vector<hsize_t>{1, kCells}));
  EXPECT_EQ(b.DatasetStorage("/plant/cure").filters, std::vector<H5Z_filter_t>{H5Z_FILTER_DEFLATE});
  EXPECT_EQ(b.DatasetStorage("/plant/cure").deflate_level, std::vector<unsigned>{9});
  for (const ExpectedDataset& expected : ExpectedNumericDatasets(history)) {
    SCOPED_TRACE(expected.path);
    EXPECT_EQ(a.ReadDoubles(expected.path).values, expected.values);
    EXPECT_EQ(b.ReadDoubles(expected.path).values, expected.values);
  }
}

TEST_F(RunFile, ChunksOfALongRunAreBoundedAndCompress) {
  const std::size_t k = 1500;
  const std::size_t n = 200;
  const loop::RunHistory history = MakeHistory(k, n);
  const std::string path = PathOf("long.h5");
  Write(path, history);
  const H5Reader file(path);

  const auto frames = file.DatasetStorage("/plant/temperature");
  ASSERT_EQ(frames.chunk.size(), 2u);
  EXPECT_EQ(frames.chunk[1], n);  // whole frames: one time step never spans chunks sideways
  EXPECT_GT(frames.chunk[0], 1u);
  EXPECT_LT(frames.chunk[0], k);
  EXPECT_LE(frames.chunk[0] * frames.chunk[1] * sizeof(double), 1u << 20);  // fits the cache
  const auto series = file.DatasetStorage("/actuator/power");
  ASSERT_EQ(series.chunk.size(), 1u);
  EXPECT_LE(series.chunk[0], k);
  EXPECT_EQ(file.ReadDoubles("/plant/temperature").values, history.plant_temperature);

  const double raw_bytes = 7.0 * k * n * sizeof(double);
  EXPECT_LT(static_cast<double>(fs::file_size(path)), 0.5 * raw_bytes);
}

TEST_F(RunFile, WritesASingleStep) {
  const loop::RunHistory history = MakeHistory(1, kCells);
  const std::string path = PathOf("one.h5");
  Write(path, history);
  const H5Reader file(path);
  for (const ExpectedDataset& expected : ExpectedNumericDatasets(history)) {
    SCOPED_TRACE(expected.path);
    const support::DatasetValues read = file.ReadDoubles(expected.path);
    EXPECT_EQ(read.shape, expected.shape);
    EXPECT_EQ(read.values, expected.values);
  }
  EXPECT_EQ(file.ReadDoubles("/plant/cure").shape, (std::vector<hsize_t>{1, kCells}));
}

TEST_F(RunFile, WritesEmptyDatasetsForZeroSteps) {
  const loop::RunHistory history = MakeHistory(0, kCells);
  const std::string path = PathOf("empty.h5");
  Write(path, history);
  const H5Reader file(path);
  for (const ExpectedDataset& expected : ExpectedNumericDatasets(history)) {
    SCOPED_TRACE(expected.path);
    const support::DatasetValues read = file.ReadDoubles(expected.path);
    EXPECT_EQ(read.shape, expected.shape);
    EXPECT_EQ(read.values, expected.values);
    EXPECT_EQ(file.ReadStringAttribute(expected.path, "units"), expected.units);
    for (unsigned d = 0; d < expected.scales.size(); ++d) {
      EXPECT_TRUE(file.IsAttached(expected.path, expected.scales[d], d));
    }
  }
  EXPECT_EQ(file.ReadDoubles("/plant/cure").shape, (std::vector<hsize_t>{0, kCells}));
  EXPECT_EQ(file.ReadDoubles("/x").values, ToVector(history.x));
}

// The last row of a K x N history.
std::vector<double> LastRow(const std::vector<double>& frames, std::size_t n) {
  return {frames.end() - static_cast<std::ptrdiff_t>(n), frames.end()};
}

TEST_F(RunFile, FinalLevelHoldsTheLastRecordOfEachFrameHistoryAndEveryStepHistory) {
  const loop::RunHistory history = MakeHistory();
  const std::string path = PathOf("final.h5");
  WriteAt(path, history, config::OutputLevel::kFinal);
  const H5Reader file(path);

  const std::vector<std::pair<std::string, const std::vector<double>*>> last_records{
      {"/plant/final_cure", &history.plant_cure},
      {"/plant/final_temperature", &history.plant_temperature},
      {"/sensor/final_temperature", &history.sensor_temperature},
      {"/estimate/final_cure", &history.estimate_cure},
      {"/estimate/final_absorption", &history.estimate_absorption},
      {"/estimate/final_cure_std", &history.estimate_cure_std},
      {"/estimate/final_absorption_std", &history.estimate_absorption_std}};
  std::vector<std::string> expected_paths{"/input/scenario"};
  for (const auto& [name, frames] : last_records) {
    SCOPED_TRACE(name);
    expected_paths.push_back(name);
    const support::DatasetValues read = file.ReadDoubles(name);
    EXPECT_EQ(read.shape, std::vector<hsize_t>{kCells});
    EXPECT_EQ(read.values, LastRow(*frames, kCells));  // exact
    EXPECT_TRUE(file.IsAttached(name, "/x", 0));
  }
  for (const ExpectedDataset& expected : ExpectedNumericDatasets(history)) {
    if (expected.shape.size() == 2) {
      EXPECT_FALSE(file.Exists(expected.path)) << expected.path;
      continue;
    }
    SCOPED_TRACE(expected.path);
    expected_paths.push_back(expected.path);
    EXPECT_EQ(file.ReadDoubles(expected.path).values, expected.values);
    EXPECT_EQ(file.ReadStringAttribute(expected.path, "units"), expected.units);
  }
  EXPECT_EQ(file.ReadStringAttribute("/plant/final_temperature", "units"), "K");
  std::sort(expected_paths.begin(), expected_paths.end());
  EXPECT_EQ(file.ListDatasets(), expected_paths);  // and nothing else
  EXPECT_EQ(file.ReadStringAttribute("/", "output_level"), "final");
  for (const auto& [name, value] : kMetrics) {
    EXPECT_EQ(file.ReadDoubleAttribute("/metrics", name), value) << name;
  }
}

TEST_F(RunFile, MetricsLevelHoldsTheMetricsTheScenarioAndTheProvenanceOnly) {
  const std::string path = PathOf("metrics.h5");
  WriteAt(path, MakeHistory(), config::OutputLevel::kMetrics);
  const H5Reader file(path);
  EXPECT_EQ(file.ListDatasets(), std::vector<std::string>{"/input/scenario"});
  EXPECT_EQ(file.ReadStringDataset("/input/scenario"), kScenario);
  for (const char* group :
       {"/plant", "/sensor", "/estimate", "/actuator", "/controller", "/x", "/time"}) {
    EXPECT_FALSE(file.Exists(group)) << group;
  }
  std::vector<std::string> names;
  for (const auto& [name, value] : kMetrics) {
    names.push_back(name);
    EXPECT_EQ(file.ReadDoubleAttribute("/metrics", name), value) << name;
  }
  EXPECT_EQ(file.AttributeNames("/metrics"), names);
  EXPECT_EQ(file.ReadStringAttribute("/", "output_level"), "metrics");
  EXPECT_EQ(file.ReadStringAttribute("/", "status"), MakeProvenance().status);
  EXPECT_EQ(file.ReadInt64Attribute("/", "seed"), MakeProvenance().seed);
  EXPECT_LT(fs::file_size(path), 16u * 1024u);
}

TEST_F(RunFile, FinalLevelOfAHistoryWithoutRecordsIsRejectedBeforeWriting) {
  const std::string path = PathOf("final.h5");
  try {
    WriteAt(path, MakeHistory(0, kCells), config::OutputLevel::kFinal);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/plant/final_cure has 0 values, expected N = 7"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(DirectoryEntries(dir_).empty());
}

TEST_F(RunFile, Float32FramesRoundTripWithinFloatRoundingAndTheRestStaysFloat64) {
  loop::RunHistory history = MakeHistory();
  // Values that a float does not hold exactly, across the range of temperatures.
  for (std::size_t i = 0; i < history.sensor_temperature.size(); ++i) {
    history.sensor_temperature[i] = 298.15 + std::sqrt(2.0) * static_cast<double>(i) + 1.0 / 3.0;
  }
  for (const config::OutputLevel level :
       {config::OutputLevel::kFull, config::OutputLevel::kFinal}) {
    SCOPED_TRACE(std::string(ToString(level)));
    const std::string path = PathOf(std::string(ToString(level)) + ".h5");
    WriteAt(path, history, level, config::FramePrecision::kFloat32);
    const H5Reader file(path);
    const std::string frames =
        level == config::OutputLevel::kFull ? "/sensor/temperature" : "/sensor/final_temperature";
    const auto type = file.DatasetType(frames);
    EXPECT_EQ(type.type_class, H5T_FLOAT);
    EXPECT_EQ(type.size, 4u);
    const std::vector<double> written = level == config::OutputLevel::kFull
                                            ? history.sensor_temperature
                                            : LastRow(history.sensor_temperature, kCells);
    const std::vector<double> read = file.ReadDoubles(frames).values;
    ASSERT_EQ(read.size(), written.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < read.size(); ++i) {
      EXPECT_EQ(read[i], static_cast<double>(static_cast<float>(written[i]))) << i;  // nearest
      worst = std::max(worst, std::abs(read[i] - written[i]) / std::abs(written[i]));
    }
    EXPECT_LE(worst, 6e-8);  // 2^-24, half a float's unit in the last place
    EXPECT_GT(worst, 0.0);   // they were rounded
    for (const std::string& other : file.ListDatasets()) {
      if (other == frames || other == "/input/scenario" || other == "/controller/status" ||
          other == "/controller/iterations") {
        continue;
      }
      EXPECT_EQ(file.DatasetType(other).size, 8u) << other;
    }
  }
}

TEST_F(RunFile, TracksNoObjectTimestamps) {
  const std::string path = PathOf("run.h5");
  Write(path, MakeHistory());
  const H5Reader file(path);
  std::vector<std::string> objects{"/",         "/plant",      "/sensor",  "/estimate",
                                   "/actuator", "/controller", "/metrics", "/input"};
  for (const std::string& dataset : file.ListDatasets()) objects.push_back(dataset);
  for (const std::string& object : objects) {
    EXPECT_EQ(file.ChangeTime(object), 0) << object;
  }
}

TEST_F(RunFile, CreatesMissingParentDirectories) {
  const std::string path = PathOf("results/sweep/a/run.h5");
  ASSERT_FALSE(fs::exists(dir_ / "results"));
  Write(path, MakeHistory());
  ASSERT_TRUE(fs::is_regular_file(path));
  const H5Reader file(path);
  EXPECT_EQ(file.ReadDoubles("/plant/cure").values, MakeHistory().plant_cure);
  EXPECT_EQ(DirectoryEntries(dir_ / "results/sweep/a"), std::vector<std::string>{"run.h5"});
}

TEST_F(RunFile, ThrowsAndLeavesNothingWhenDirectoryCannotBeCreated) {
  std::ofstream(dir_ / "blocker") << "a regular file, not a directory\n";
  const std::string path = PathOf("blocker/sub/run.h5");
  try {
    Write(path, MakeHistory());
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("blocker/sub"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(DirectoryEntries(dir_), std::vector<std::string>{"blocker"});
}

TEST_F(RunFile, Hdf5FailureThrowsQuietlyAndLeavesNoFileNorTemporary) {
  const std::string path = PathOf("run.h5");
  const std::map<std::string, double> bad_metrics{{"", 1.0}, {"cure_rmse", 0.5}};  // no name
  H5E_auto2_t before_function = nullptr;
  void* before_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &before_function, &before_data);

  ::testing::internal::CaptureStderr();
  std::string message;
  try {
    Write(path, MakeHistory(), bad_metrics);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  const std::string printed = ::testing::internal::GetCapturedStderr();

  ASSERT_FALSE(message.empty()) << "expected std::runtime_error";
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("attribute '' of /metrics"), std::string::npos) << message;
  EXPECT_EQ(printed, "");  // HDF5's own error printing is off
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(DirectoryEntries(dir_).empty());  // the temporary is gone too

  H5E_auto2_t after_function = nullptr;
  void* after_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &after_function, &after_data);
  EXPECT_EQ(after_function, before_function);  // the caller's error handler is restored
  EXPECT_EQ(after_data, before_data);
}

TEST_F(RunFile, Hdf5FailureKeepsAPreviousFileAtPathUntouched) {
  const std::string path = PathOf("run.h5");
  Write(path, MakeHistory());
  const std::vector<char> before = FileBytes(path);
  EXPECT_THROW(Write(path, MakeHistory(), {{"", 1.0}}), std::runtime_error);
  EXPECT_EQ(FileBytes(path), before);
  EXPECT_EQ(DirectoryEntries(dir_), std::vector<std::string>{"run.h5"});
}

TEST_F(RunFile, ThrowsAndRemovesTemporaryWhenPathIsADirectory) {
  const std::string path = PathOf("taken");
  fs::create_directory(path);
  try {
    Write(path, MakeHistory());
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'" + path + "'"), std::string::npos) << message;
    EXPECT_NE(message.find("renaming"), std::string::npos) << message;
  }
  EXPECT_TRUE(fs::is_directory(path));
  EXPECT_TRUE(fs::is_empty(path));
  EXPECT_EQ(DirectoryEntries(dir_), std::vector<std::string>{"taken"});
}

TEST_F(RunFile, RejectsHistoryOfInconsistentSizesBeforeWriting) {
  loop::RunHistory history = MakeHistory();
  history.plant_cure.pop_back();
  const std::string path = PathOf("run.h5");
  try {
    Write(path, history);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("/plant/cure has 34 values, expected K x N = 35"), std::string::npos)
        << message;
  }
  EXPECT_TRUE(DirectoryEntries(dir_).empty());
}

TEST_F(RunFile, ReplacesAnExistingFile) {
  const std::string path = PathOf("run.h5");
  Write(path, MakeHistory(3, 4));
  Write(path, MakeHistory());
  const H5Reader file(path);
  EXPECT_EQ(file.ReadDoubles("/plant/cure").shape, (std::vector<hsize_t>{kSteps, kCells}));
  EXPECT_EQ(DirectoryEntries(dir_), std::vector<std::string>{"run.h5"});
}

TEST_F(RunFile, SameContentAndProvenanceGiveByteIdenticalFiles) {
  const std::string first = PathOf("first.h5");
  const std::string second = PathOf("second/run.h5");  // another name, another directory
  Write(first, MakeHistory());
  Write(second, MakeHistory());
  const std::vector<char> a = FileBytes(first);
  const std::vector<char> b = FileBytes(second);
  ASSERT_GT(a.size(), 0u);
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "files differ at byte "
                      << (std::mismatch(a.begin(), a.end(), b.begin(), b.end()).first - a.begin());
}

TEST_F(RunFile, StoredDatasetBytesDoNotDependOnProvenance) {
  Provenance other = MakeProvenance();
  other.created = "2031-12-31T23:59:59Z";
  other.host = "a-much-longer-host-name.example.org";
  other.command_line += " --set setpoint.cure=0.7 --set controller.horizon.prediction=12";
  other.seed = 8;
  const std::string first = PathOf("first.h5");
  const std::string second = PathOf("second.h5");
  StorageOptions every_dataset_chunked;
  every_dataset_chunked.contiguous_max_bytes = 0;
  const loop::RunHistory history = MakeHistory();
  const Provenance provenance = MakeProvenance();
  WriteRunFile(first, {history, kMetrics, kScenario, provenance, config::OutputLevel::kFull,
                       config::FramePrecision::kFloat64, every_dataset_chunked});
  WriteRunFile(second, {history, kMetrics, kScenario, other, config::OutputLevel::kFull,
                        config::FramePrecision::kFloat64, every_dataset_chunked});
  ASSERT_NE(FileBytes(first), FileBytes(second));

  const H5Reader a(first);
  const H5Reader b(second);
  for (const ExpectedDataset& expected : ExpectedNumericDatasets(MakeHistory())) {
    SCOPED_TRACE(expected.path);
    const auto chunks = a.StoredChunks(expected.path);
    ASSERT_FALSE(chunks.empty());
    EXPECT_EQ(chunks, b.StoredChunks(expected.path));  // the compressed bytes on disk
  }
  EXPECT_EQ(a.ReadStringDataset("/input/scenario"), b.ReadStringDataset("/input/scenario"));
}

TEST_F(RunFile, ConcurrentWritesFromSeveralThreadsAllSucceed) {
  constexpr int kThreads = 4;
  constexpr int kFilesPerThread = 3;
  std::vector<std::thread> threads;
  std::vector<std::string> errors(kThreads);
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      try {
        for (int f = 0; f < kFilesPerThread; ++f) {
          const auto name = "run-" + std::to_string(t) + "-" + std::to_string(f) + ".h5";
          Write(PathOf(name), MakeHistory(kSteps + t, kCells + f));
        }
      } catch (const std::exception& e) {
        errors[t] = e.what();
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(errors[t], "") << "thread " << t;
    for (int f = 0; f < kFilesPerThread; ++f) {
      const auto name = "run-" + std::to_string(t) + "-" + std::to_string(f) + ".h5";
      const H5Reader file(PathOf(name));
      EXPECT_EQ(file.ReadDoubles("/sensor/temperature").values,
                MakeHistory(kSteps + t, kCells + f).sensor_temperature)
          << name;
    }
  }
  EXPECT_EQ(DirectoryEntries(dir_).size(), static_cast<std::size_t>(kThreads * kFilesPerThread));
}

TEST_F(RunFile, FullDiskThrowsNamingThePathAndLeavesNoTemporary) {
  const testing::TmpfsMount mount(dir_ / "full", "size=300k");
  if (!mount.mounted()) GTEST_SKIP() << mount.why_not();
  loop::RunHistory history = MakeHistory(400, 200);  // about 5 MB of values
  for (std::size_t i = 0; i < history.plant_cure.size(); ++i) {
    history.plant_cure[i] = std::sin(1e3 * static_cast<double>(i));  // does not compress away
  }
  const std::string path = PathOf("full/run.h5");
  ::testing::internal::CaptureStderr();
  std::string message;
  try {
    Write(path, history);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  ASSERT_FALSE(message.empty()) << "expected std::runtime_error";
  EXPECT_NE(message.find("cannot write run file '" + path + "'"), std::string::npos) << message;
  EXPECT_NE(message.find("No space left on device"), std::string::npos) << message;
  EXPECT_TRUE(DirectoryEntries(dir_ / "full").empty());
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0) << "HDF5 objects left open";

  // The disk is usable again once there is room: a small file is written in full.
  Write(path, MakeHistory());
  const H5Reader file(path);
  EXPECT_EQ(file.ReadDoubles("/plant/cure").values, MakeHistory().plant_cure);
}

TEST_F(RunFile, TemporaryNamesCarryTheHostAndTheProcess) {
  // What a later run needs to tell a dead writer's leftover from a live one's file.
  const std::string path = PathOf("run.h5");
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  const std::string expected_prefix =
      std::string("run.h5.tmp-") + host + "-" + std::to_string(getpid()) + "-";
  const std::string temporary = common::TemporaryFileName(path);
  EXPECT_EQ(fs::path(temporary).filename().string().rfind(expected_prefix, 0), 0u) << temporary;
}

}  // namespace
}  // namespace curesim::io
