// Tests of the run-file comparison (io/compare.hpp) on small hand-made files: written by the real
// writer from a hand-built history, then edited through the HDF5 C API where the writer cannot
// produce the case (a missing dataset, another element type).

#include "curesim/io/compare.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/io/run_file.hpp"
#include "curesim/io/run_file_layout.hpp"
#include "support/hdf5_reader.hpp"
#include "support/test_directory.hpp"

namespace curesim::io {
namespace {

namespace fs = std::filesystem;
using support::H5Check;
using support::H5Id;

constexpr std::size_t kSteps = 4;
constexpr std::size_t kCells = 5;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> Frames(std::size_t k, std::size_t n, double offset) {
  std::vector<double> v(k * n);
  for (std::size_t i = 0; i < k * n; ++i) v[i] = offset + 0.125 * static_cast<double>(i);
  return v;
}

std::vector<double> Series(std::size_t k, double offset, double step) {
  std::vector<double> v(k);
  for (std::size_t i = 0; i < k; ++i) v[i] = offset + step * static_cast<double>(i);
  return v;
}

// time = 0, 0.05, 0.1, 0.15 s; x = 0.05, 0.15, ..., 0.45 m.
loop::RunHistory MakeHistory(std::size_t k = kSteps) {
  loop::RunHistory h;
  h.x.resize(kCells);
  h.absorption.resize(kCells);
  for (std::size_t j = 0; j < kCells; ++j) {
    h.x[static_cast<Eigen::Index>(j)] = 0.1 * static_cast<double>(j) + 0.05;
    h.absorption[static_cast<Eigen::Index>(j)] = 1.0;
  }
  h.time = Series(k, 0.0, 0.05);
  h.position = Series(k, 0.2, 0.01);
  h.velocity = Series(k, 0.2, 0.0);
  h.power = Series(k, 300.0, -10.0);
  h.plant_cure = Frames(k, kCells, 0.0);
  h.plant_temperature = Frames(k, kCells, 298.0);
  h.sensor_temperature = Frames(k, kCells, 298.5);
  h.estimate_cure = Frames(k, kCells, 0.0);
  h.estimate_absorption = std::vector<double>(k * kCells, 1.0);
  h.estimate_cure_std = std::vector<double>(k * kCells, 0.0);
  h.estimate_absorption_std = std::vector<double>(k * kCells, 0.0);
  h.estimate_thermal_gain = Series(k, 6.7, 0.01);
  h.estimate_thermal_gain_std = Series(k, 0.6, -0.1);
  h.solve_time = Series(k, 1e-3, 1e-4);
  h.solver_cost = Series(k, 4.0, -0.5);
  h.solver_status.assign(k, 0);
  h.solver_iterations.assign(k, 3);
  return h;
}

const std::map<std::string, double> kMetrics{
    {"cure_mean", 0.5}, {"energy", 900.0}, {"solve_time_max", 2e-3}, {"solve_time_median", 1e-3}};
const std::string kScenario = "name: small\nseed: 1\nsetpoint:\n  cure: 0.6\n";

struct RunContent {
  loop::RunHistory history = MakeHistory();
  std::map<std::string, double> metrics = kMetrics;
  std::string scenario = kScenario;
  Provenance provenance;
  config::OutputLevel level = config::OutputLevel::kFull;
  config::FramePrecision frames = config::FramePrecision::kFloat64;
};

class CompareTest : public ::testing::Test {
 protected:
  void SetUp() override { Write(golden_, RunContent{}); }

  static void Write(const std::string& path, const RunContent& run) {
    WriteRunFile(path,
                 {run.history, run.metrics, run.scenario, run.provenance, run.level, run.frames});
  }

  CompareReport CompareWith(const RunContent& result, const CompareOptions& options = {}) {
    Write(result_, result);
    return CompareRunFiles(golden_, result_, options);
  }

  static const ItemComparison& Item(const CompareReport& report, const std::string& path) {
    for (const ItemComparison& item : report.items) {
      if (item.path == path) return item;
    }
    throw std::runtime_error("no item " + path + " in the report");
  }

  const testing::TestDirectory directory_{
      std::string("compare-") + ::testing::UnitTest::GetInstance()->current_test_info()->name()};
  const fs::path dir_ = directory_.path();
  const std::string golden_ = (dir_ / "golden.h5").string();
  const std::string result_ = (dir_ / "result.h5").string();
};

// Index (k, j) of a K x N frame.
std::size_t At(std::size_t k, std::size_t j) { return k * kCells + j; }

TEST_F(CompareTest, SameContentWithOtherProvenanceIsWithinTolerance) {
  RunContent result;
  result.provenance.created = "2031-01-01T00:00:00Z";
  result.provenance.host = "elsewhere";
  result.provenance.command_line = "curesim run other.yaml";
  result.history.solve_time = Series(kSteps, 5.0, 1.0);  // wall clock: ignored
  result.metrics["solve_time_max"] = 9.0;
  const CompareReport report = CompareWith(result);
  EXPECT_FALSE(report.Differs()) << FormatCompareTable(report);
  EXPECT_EQ(Item(report, "/@created").status, ItemStatus::kIgnored);
  EXPECT_EQ(Item(report, "/@host").status, ItemStatus::kIgnored);
  EXPECT_EQ(Item(report, "/@command_line").status, ItemStatus::kIgnored);
  EXPECT_EQ(Item(report, "/@git_commit").status, ItemStatus::kIgnored);
  EXPECT_EQ(Item(report, "/@software_version").status, ItemStatus::kIgnored);
  EXPECT_EQ(Item(report, "/controller/solve_time").status, ItemStatus::kIgnored);
  EXPECT_EQ(Item(report, "/metrics@solve_time_max").status, ItemStatus::kIgnored);
  EXPECT_EQ(Item(report, "/metrics@cure_mean").status, ItemStatus::kWithinTolerance);
  EXPECT_EQ(Item(report, "/@status").status, ItemStatus::kWithinTolerance);
  EXPECT_EQ(Item(report, "/plant/cure@units").status, ItemStatus::kWithinTolerance);
  EXPECT_EQ(Item(report, "/plant/cure").count, kSteps * kCells);
  EXPECT_FALSE(Item(report, "/plant/cure").max_abs_error) << "no difference, no location";
}

// A panel's history: rows y = 0.1 and 0.3 m of the strip's cells.
loop::RunHistory MakePanelHistory() {
  loop::RunHistory h = MakeHistory();
  h.y = Eigen::Vector2d(0.1, 0.3);
  h.absorption = Eigen::VectorXd::Ones(2 * kCells);
  for (std::vector<double>* frames :
       {&h.plant_cure, &h.plant_temperature, &h.sensor_temperature, &h.estimate_cure,
        &h.estimate_absorption, &h.estimate_cure_std, &h.estimate_absorption_std}) {
    frames->resize(2 * frames->size(), 0.25);
  }
  h.position_y = Series(kSteps, 0.1, 0.0);
  h.arc_length = Series(kSteps, 0.0, 0.01);
  return h;
}

TEST_F(CompareTest, APanelsDifferenceIsLocatedInTimeXAndY) {
  RunContent golden;
  golden.history = MakePanelHistory();
  Write(golden_, golden);
  RunContent result = golden;
  result.history.plant_cure[2 * (2 * kCells) + kCells + 3] += 1e-3;  // k = 2, row 1, column 3
  const CompareReport report = CompareWith(result);
  const ItemComparison& cure = Item(report, "/plant/cure");
  EXPECT_EQ(cure.status, ItemStatus::kDiffers);
  ASSERT_TRUE(cure.max_abs_error);
  EXPECT_EQ(cure.max_abs_error->index, (std::vector<std::uint64_t>{2, 1, 3}));
  EXPECT_DOUBLE_EQ(*cure.max_abs_error->time_s, 0.1);
  EXPECT_DOUBLE_EQ(*cure.max_abs_error->y_m, 0.3);
  EXPECT_DOUBLE_EQ(*cure.max_abs_error->x_m, 0.35);
  EXPECT_NE(FormatCompareTable(report).find("at t=0.1 s, x=0.35 m, y=0.3 m"), std::string::npos);
  EXPECT_EQ(Item(report, "/actuator/position_y").status, ItemStatus::kWithinTolerance);
  EXPECT_EQ(report.DifferingCount(), 1u);
}

TEST_F(CompareTest, ReportsFailingCountFractionAndWhereTheMaxErrorsAre) {
  RunContent result;
  result.history.plant_cure[At(2, 3)] += 1e-3;  // the largest absolute error
  result.history.plant_cure[At(0, 1)] += 5e-4;  // small value: the largest relative error
  const CompareReport report = CompareWith(result);
  ASSERT_TRUE(report.Differs());
  const ItemComparison& cure = Item(report, "/plant/cure");
  EXPECT_EQ(cure.status, ItemStatus::kDiffers);
  EXPECT_EQ(cure.count, kSteps * kCells);
  EXPECT_EQ(cure.failing, 2u);
  EXPECT_DOUBLE_EQ(cure.FailingFraction(), 2.0 / (kSteps * kCells));
  ASSERT_TRUE(cure.max_abs_error);
  EXPECT_EQ(cure.max_abs_error->index, (std::vector<std::uint64_t>{2, 3}));
  EXPECT_DOUBLE_EQ(*cure.max_abs_error->time_s, 0.1);
  EXPECT_DOUBLE_EQ(*cure.max_abs_error->x_m, 0.35);
  EXPECT_NEAR(cure.max_abs_error->error, 1e-3, 1e-15);
  EXPECT_DOUBLE_EQ(cure.max_abs_error->golden, MakeHistory().plant_cure[At(2, 3)]);
  ASSERT_TRUE(cure.max_rel_error);
  EXPECT_EQ(cure.max_rel_error->index, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_DOUBLE_EQ(*cure.max_rel_error->time_s, 0.0);
  EXPECT_DOUBLE_EQ(*cure.max_rel_error->x_m, 0.15);
  EXPECT_NEAR(cure.max_rel_error->error, 5e-4 / 0.125, 1e-12);
  EXPECT_EQ(Item(report, "/plant/temperature").status, ItemStatus::kWithinTolerance);
  EXPECT_EQ(report.DifferingCount(), 1u);

  // A K-long series is located in time only.
  result.history.power[3] += 1.0;
  const CompareReport with_power = CompareWith(result);
  const ItemComparison& power = Item(with_power, "/actuator/power");
  ASSERT_TRUE(power.max_abs_error);
  EXPECT_DOUBLE_EQ(*power.max_abs_error->time_s, 0.15);
  EXPECT_FALSE(power.max_abs_error->x_m);
}

TEST_F(CompareTest, TheTestIsAtolPlusRtolTimesGolden) {
  RunContent result;
  const double g = MakeHistory().power[1];  // 290 W
  CompareOptions options;
  options.defaults = {1e-6, 1e-3};
  result.history.power[1] = g + 0.99 * (1e-3 + 1e-6 * g);
  EXPECT_FALSE(CompareWith(result, options).Differs());
  result.history.power[1] = g + 1.01 * (1e-3 + 1e-6 * g);
  EXPECT_TRUE(CompareWith(result, options).Differs());
}

TEST_F(CompareTest, NanAtTheSamePlaceCountsAsEqual) {
  RunContent golden;
  golden.history.estimate_cure_std[At(1, 2)] = kNaN;
  golden.history.solver_cost[2] = kInf;
  Write(golden_, golden);
  const CompareReport same = CompareWith(golden);
  EXPECT_FALSE(same.Differs()) << FormatCompareTable(same);

  RunContent moved = golden;  // the NaN elsewhere: both places fail
  moved.history.estimate_cure_std[At(1, 2)] = 0.0;
  moved.history.estimate_cure_std[At(2, 2)] = kNaN;
  const CompareReport moved_report = CompareWith(moved);
  const ItemComparison& item = Item(moved_report, "/estimate/cure_std");
  EXPECT_EQ(item.status, ItemStatus::kDiffers);
  EXPECT_EQ(item.failing, 2u);
  EXPECT_EQ(item.nonfinite_failing, 2u);
  ASSERT_TRUE(item.first_nonfinite_failure);
  EXPECT_EQ(item.first_nonfinite_failure->index, (std::vector<std::uint64_t>{1, 2}));
}

TEST_F(CompareTest, NonFiniteResultWhereGoldenIsFiniteFailsWhateverTheTolerance) {
  CompareOptions loose;
  loose.defaults = {1e300, 1e300};
  for (const double bad : {kNaN, kInf, -kInf}) {
    RunContent result;
    result.history.plant_temperature[At(3, 4)] = bad;
    const CompareReport report = CompareWith(result, loose);
    const ItemComparison& item = Item(report, "/plant/temperature");
    EXPECT_EQ(item.status, ItemStatus::kDiffers) << bad;
    EXPECT_EQ(item.failing, 1u);
    EXPECT_EQ(item.nonfinite_failing, 1u);
    ASSERT_TRUE(item.first_nonfinite_failure);
    EXPECT_DOUBLE_EQ(*item.first_nonfinite_failure->time_s, 0.15);
    EXPECT_DOUBLE_EQ(*item.first_nonfinite_failure->x_m, 0.45);
    EXPECT_NE(FormatCompareJson(report).find("\"first_nonfinite_failure\": {"), std::string::npos);
  }
  RunContent wrong_infinity;  // -inf against +inf
  RunContent golden;
  golden.history.solver_cost[0] = kInf;
  Write(golden_, golden);
  wrong_infinity.history.solver_cost[0] = -kInf;
  EXPECT_EQ(Item(CompareWith(wrong_infinity, loose), "/controller/cost").status,
            ItemStatus::kDiffers);
}

TEST_F(CompareTest, ShapeMismatchIsReportedAndItsValuesAreNotCompared) {
  RunContent shorter;
  shorter.history = MakeHistory(kSteps - 1);
  const CompareReport report = CompareWith(shorter);
  ASSERT_TRUE(report.Differs());
  const ItemComparison& cure = Item(report, "/plant/cure");
  EXPECT_EQ(cure.status, ItemStatus::kShapeMismatch);
  EXPECT_EQ(cure.golden_shape, (std::vector<std::uint64_t>{kSteps, kCells}));
  EXPECT_EQ(cure.result_shape, (std::vector<std::uint64_t>{kSteps - 1, kCells}));
  EXPECT_EQ(cure.count, 0u);
  EXPECT_EQ(Item(report, "/time").status, ItemStatus::kShapeMismatch);
  EXPECT_EQ(Item(report, "/plant/absorption").status, ItemStatus::kWithinTolerance);
  const std::string table = FormatCompareTable(report);
  EXPECT_NE(table.find("SHAPE"), std::string::npos) << table;
  EXPECT_NE(table.find("golden float64 4 x 5, result float64 3 x 5"), std::string::npos) << table;
}

void DeleteDataset(const std::string& file_name, const std::string& path) {
  const H5Id file(H5Fopen(file_name.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose, "opening");
  H5Check(H5Ldelete(file.get(), path.c_str(), H5P_DEFAULT), "deleting " + path);
}

// Replaces `path` by a float64 dataset of the same values (written as int32 by curesim).
void RewriteAsDoubles(const std::string& file_name, const std::string& path,
                      const std::vector<double>& values) {
  DeleteDataset(file_name, path);
  const H5Id file(H5Fopen(file_name.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose, "opening");
  const hsize_t dims[1] = {values.size()};
  const H5Id space(H5Screate_simple(1, dims, nullptr), H5Sclose, "dataspace");
  const H5Id dataset(H5Dcreate2(file.get(), path.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT),
                     H5Dclose, "creating " + path);
  H5Check(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          "writing " + path);
}

TEST_F(CompareTest, MissingDatasetOnEitherSideIsReported) {
  Write(result_, RunContent{});
  DeleteDataset(result_, "/estimate/cure");
  DeleteDataset(golden_, "/plant/absorption");
  const CompareReport report = CompareRunFiles(golden_, result_);
  EXPECT_EQ(Item(report, "/estimate/cure").status, ItemStatus::kMissingInResult);
  EXPECT_EQ(Item(report, "/estimate/cure").result_type, "");
  EXPECT_EQ(Item(report, "/estimate/cure@units").status, ItemStatus::kMissingInResult);
  EXPECT_EQ(Item(report, "/plant/absorption").status, ItemStatus::kMissingInGolden);
  EXPECT_EQ(Item(report, "/plant/absorption").golden_type, "");
  EXPECT_EQ(Item(report, "/plant/cure").status, ItemStatus::kWithinTolerance);
  const std::string json = FormatCompareJson(report);
  EXPECT_NE(json.find("\"status\": \"missing_in_result\""), std::string::npos);
  EXPECT_NE(json.find("\"status\": \"missing_in_golden\""), std::string::npos);
}

TEST_F(CompareTest, DtypeMismatchIsReported) {
  Write(result_, RunContent{});
  RewriteAsDoubles(result_, "/controller/iterations", std::vector<double>(kSteps, 3.0));
  const CompareReport report = CompareRunFiles(golden_, result_);
  const ItemComparison& item = Item(report, "/controller/iterations");
  EXPECT_EQ(item.status, ItemStatus::kTypeMismatch);
  EXPECT_EQ(item.golden_type, "int32");
  EXPECT_EQ(item.result_type, "float64");
  EXPECT_NE(FormatCompareTable(report).find("DTYPE"), std::string::npos);
}

TEST_F(CompareTest, PerDatasetToleranceAppliesToItsPathAndBelow) {
  RunContent result;
  for (double& t : result.history.plant_temperature) t *= 1.0 + 1e-7;
  for (double& t : result.history.sensor_temperature) t *= 1.0 + 1e-7;
  EXPECT_TRUE(CompareWith(result).Differs()) << "the default rtol 1e-9 catches 1e-7";

  CompareOptions options;
  options.tolerances["/plant/temperature"] = {1e-6, std::nullopt};
  CompareReport report = CompareWith(result, options);
  EXPECT_EQ(Item(report, "/plant/temperature").status, ItemStatus::kWithinTolerance);
  EXPECT_EQ(Item(report, "/plant/temperature").tolerance->rtol, 1e-6);
  EXPECT_EQ(Item(report, "/plant/temperature").tolerance->atol, config::kDefaultAbsoluteTolerance)
      << "atol not given: the default";
  EXPECT_EQ(Item(report, "/sensor/temperature").status, ItemStatus::kDiffers);

  // A group covers its datasets; the most specific entry wins, field by field; / covers all.
  options.tolerances = config::LoadToleranceText(
      "/: {rtol: 1.0e-6}\n/plant: {atol: 0.5}\n/plant/temperature: {rtol: 1.0e-8}\n", "t.yaml");
  report = CompareWith(result, options);
  EXPECT_EQ(Item(report, "/plant/temperature").tolerance->rtol, 1e-8);
  EXPECT_EQ(Item(report, "/plant/temperature").tolerance->atol, 0.5);
  EXPECT_EQ(Item(report, "/plant/temperature").status, ItemStatus::kWithinTolerance)
      << "3e-5 K is within 0.5 K";
  EXPECT_EQ(Item(report, "/plant/cure").tolerance->atol, 0.5);
  EXPECT_EQ(Item(report, "/sensor/temperature").tolerance->rtol, 1e-6);
  EXPECT_EQ(Item(report, "/sensor/temperature").status, ItemStatus::kWithinTolerance);
  EXPECT_EQ(Item(report, "/metrics@energy").tolerance->rtol, 1e-6);
  EXPECT_TRUE(report.unused_tolerances.empty());

  options.tolerances["/plant/cur"] = {1.0, 1.0};  // a typo matches nothing: reported
  report = CompareWith(result, options);
  EXPECT_EQ(report.unused_tolerances, std::vector<std::string>{"/plant/cur"});
  EXPECT_NE(FormatCompareTable(report).find("tolerance entry /plant/cur matches no numeric item"),
            std::string::npos);
}

TEST_F(CompareTest, MetricsAttributesAreComparedWithTheirOwnTolerance) {
  RunContent result;
  result.metrics["cure_mean"] = 0.5 + 1e-6;
  CompareReport report = CompareWith(result);
  const ItemComparison& metric = Item(report, "/metrics@cure_mean");
  EXPECT_TRUE(metric.is_attribute);
  EXPECT_EQ(metric.status, ItemStatus::kDiffers);
  ASSERT_TRUE(metric.max_abs_error);
  EXPECT_TRUE(metric.max_abs_error->index.empty());
  EXPECT_EQ(report.DifferingCount(), 1u);

  CompareOptions options;
  options.tolerances["/metrics@cure_mean"] = {1e-5, std::nullopt};
  EXPECT_FALSE(CompareWith(result, options).Differs());

  result.metrics.erase("energy");
  result.metrics["energy_j"] = 900.0;
  report = CompareWith(result, options);
  EXPECT_EQ(Item(report, "/metrics@energy").status, ItemStatus::kMissingInResult);
  EXPECT_EQ(Item(report, "/metrics@energy_j").status, ItemStatus::kMissingInGolden);
}

TEST_F(CompareTest, StringsAreComparedExactlyAndTheFirstDifferingLineIsShown) {
  RunContent result;
  result.scenario = "name: small\nseed: 1\nsetpoint:\n  cure: 0.61\n";
  result.provenance.status = "stopped at t_end";
  const CompareReport report = CompareWith(result);
  const ItemComparison& scenario = Item(report, "/input/scenario");
  EXPECT_EQ(scenario.status, ItemStatus::kDiffers);
  EXPECT_FALSE(scenario.tolerance);
  EXPECT_EQ(scenario.first_difference, "line 4: golden \"  cure: 0.6\", result \"  cure: 0.61\"");
  EXPECT_EQ(Item(report, "/@status").status, ItemStatus::kDiffers);
  EXPECT_EQ(Item(report, "/@status").first_difference,
            "golden \"complete\", result \"stopped at t_end\"");
  const std::string table = FormatCompareTable(report);
  EXPECT_NE(table.find("/input/scenario  line 4"), std::string::npos) << table;
}

TEST_F(CompareTest, MissingOrNonHdf5FilesAreInputErrors) {
  const std::string text_file = (dir_ / "not.h5").string();
  std::ofstream(text_file) << "name: not hdf5\n";
  for (const auto& [golden, result, message] :
       {std::tuple{golden_, (dir_ / "nope.h5").string(), std::string("no such file")},
        std::tuple{text_file, golden_, std::string("not an HDF5 file")},
        std::tuple{golden_, dir_.string(), std::string("is a directory")}}) {
    try {
      CompareRunFiles(golden, result);
      ADD_FAILURE() << "no InputError for " << message;
    } catch (const common::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

TEST_F(CompareTest, JsonReportHasTheDocumentedTopLevelFields) {
  RunContent result;
  result.history.plant_cure[At(3, 0)] = 7.0;
  const std::string json = FormatCompareJson(CompareWith(result));
  for (const char* field :
       {"\"format\": \"curesim-compare\"", "\"version\": 1", "\"verdict\": \"differs\"",
        "\"output_level\": {\"golden\": \"full\", \"result\": \"full\"}",
        "\"default_tolerance\": {\"rtol\": 1e-09, \"atol\": 1e-12}",
        "\"items_compared\": ", "\"items_differing\": 1", "\"unused_tolerances\": []",
        "{\"path\": \"/plant/cure\", \"kind\": \"dataset\", \"status\": \"differs\", "
        "\"dtype\": {\"golden\": \"float64\", \"result\": \"float64\"}, "
        "\"shape\": {\"golden\": [4, 5], \"result\": [4, 5]}, "
        "\"tolerance\": {\"rtol\": 1e-09, \"atol\": 1e-12}, \"count\": 20, \"failing\": 1, "
        "\"failing_fraction\": 0.05, \"nonfinite_failing\": 0, "
        "\"max_abs_error\": {\"value\": 5.125, \"index\": [3, 0], \"time\": 0.15000000000000002, "
        "\"x\": 0.05, \"golden\": 1.875, \"result\": 7}"}) {
    EXPECT_NE(json.find(field), std::string::npos) << field << "\n" << json;
  }
}

TEST_F(CompareTest, TwoFilesOfTheSameLowerLevelCompareLikeFullOnes) {
  for (const config::OutputLevel level :
       {config::OutputLevel::kFinal, config::OutputLevel::kMetrics}) {
    SCOPED_TRACE(std::string(ToString(level)));
    RunContent golden;
    golden.level = level;
    Write(golden_, golden);
    RunContent same = golden;
    same.provenance.host = "another-host";
    const CompareReport report = CompareWith(same);
    EXPECT_FALSE(report.Differs()) << FormatCompareTable(report);
    EXPECT_EQ(report.golden_level, std::string(ToString(level)));
    EXPECT_EQ(report.result_level, std::string(ToString(level)));
    EXPECT_EQ(FormatCompareTable(report).find("levels  "), std::string::npos);

    RunContent other = golden;
    other.metrics["energy"] = 901.0;
    other.history.plant_cure.back() = 9.0;  // in /plant/final_cure at the final level
    const CompareReport differs = CompareWith(other);
    EXPECT_EQ(Item(differs, "/metrics@energy").status, ItemStatus::kDiffers);
    if (level == config::OutputLevel::kFinal) {
      EXPECT_EQ(Item(differs, "/plant/final_cure").status, ItemStatus::kDiffers);
      EXPECT_EQ(Item(differs, "/plant/final_cure").failing, 1u);
      EXPECT_EQ(differs.DifferingCount(), 2u) << FormatCompareTable(differs);
    } else {
      EXPECT_EQ(differs.DifferingCount(), 1u) << FormatCompareTable(differs);
    }
  }
}

TEST_F(CompareTest, FilesOfTwoLevelsReportWhatTheLowerOneLacksAndSaySo) {
  RunContent metrics;
  metrics.level = config::OutputLevel::kMetrics;
  const CompareReport report = CompareWith(metrics);
  ASSERT_TRUE(report.Differs());
  EXPECT_EQ(report.golden_level, std::string("full"));
  EXPECT_EQ(report.result_level, std::string("metrics"));
  EXPECT_EQ(Item(report, "/@output_level").status, ItemStatus::kDiffers);
  for (const char* path : {"/plant/cure", "/sensor/temperature", "/actuator/power", "/time", "/x",
                           "/plant", "/controller"}) {
    EXPECT_EQ(Item(report, path).status, ItemStatus::kMissingInResult) << path;
  }
  // What both levels write still compares, and passes.
  EXPECT_EQ(Item(report, "/metrics@energy").status, ItemStatus::kWithinTolerance);
  EXPECT_EQ(Item(report, "/input/scenario").status, ItemStatus::kWithinTolerance);
  const std::string table = FormatCompareTable(report);
  EXPECT_NE(table.find("levels  the files were written at different output levels (golden "
                       "`full`, result `metrics`)"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("MISSING  /plant/cure "), std::string::npos) << table;
  EXPECT_NE(FormatCompareJson(report).find(
                "\"output_level\": {\"golden\": \"full\", \"result\": \"metrics\"}"),
            std::string::npos);

  // Full against final: the histories over (time, x) are missing, their last records extra.
  RunContent final_level;
  final_level.level = config::OutputLevel::kFinal;
  const CompareReport versus_final = CompareWith(final_level);
  EXPECT_EQ(Item(versus_final, "/plant/cure").status, ItemStatus::kMissingInResult);
  EXPECT_EQ(Item(versus_final, "/plant/final_cure").status, ItemStatus::kMissingInGolden);
  EXPECT_EQ(Item(versus_final, "/actuator/power").status, ItemStatus::kWithinTolerance);
  EXPECT_EQ(Item(versus_final, "/time").status, ItemStatus::kWithinTolerance);
}

TEST_F(CompareTest, Float32FramesAgainstFloat64OnesAreADtypeMismatch) {
  RunContent result;
  result.frames = config::FramePrecision::kFloat32;
  const CompareReport report = CompareWith(result);
  EXPECT_EQ(Item(report, "/sensor/temperature").status, ItemStatus::kTypeMismatch);
  EXPECT_EQ(Item(report, "/sensor/temperature").result_type, "float32");
  EXPECT_EQ(report.DifferingCount(), 1u) << FormatCompareTable(report);
}

TEST_F(CompareTest, JsonWritesNonFiniteNumbersAsStrings) {
  RunContent golden;
  golden.history.solver_cost[0] = kInf;
  Write(golden_, golden);
  RunContent result = golden;
  result.history.solver_cost[0] = -kInf;
  result.history.plant_temperature[At(3, 4)] = kNaN;
  const std::string json = FormatCompareJson(CompareWith(result));
  EXPECT_NE(json.find(R"("first_nonfinite_failure": {"value": "inf", "index": [0], "time": 0, )"
                      R"("x": null, "golden": "inf", "result": "-inf"})"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find(R"("index": [3, 4], "time": 0.15000000000000002, "x": 0.45, "golden": )"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find(R"(, "result": "nan"})"), std::string::npos) << json;
}

TEST_F(CompareTest, JsonEscapesStringsAndReplacesBytesThatAreNotUtf8) {
  RunContent result;
  result.scenario = "name: \"sm\\all\"\tx\x01\xe9\nseed: 1\nsetpoint:\n  cure: 0.6\n";
  const std::string json = FormatCompareJson(CompareWith(result));
  // The string report quotes the line (\" \\ \t), JSON escapes that again, and the byte that is
  // not UTF-8 becomes U+FFFD, so the report stays valid JSON.
  EXPECT_NE(json.find(R"("first_difference": "line 1: golden \"name: small\", result )"
                      R"(\"name: \\\"sm\\\\all\\\"\\tx\u0001)"
                      "\xef\xbf\xbd"
                      R"(\""})"),
            std::string::npos)
      << json;
}

TEST_F(CompareTest, ReadsWhileOtherThreadsWriteRunFiles) {
  // The reader and the writer share one HDF5 lock; HDF5 itself is not assumed thread-safe.
  Write(result_, RunContent{});
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 5; ++i) {
        if (t % 2 == 0) {
          Write((dir_ / ("w" + std::to_string(t) + ".h5")).string(), RunContent{});
        } else {
          EXPECT_FALSE(CompareRunFiles(golden_, result_).Differs());
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
}

// A dimension scale deleted from a file leaves references to it that dangle. Comparing either way
// reports the missing /x, keeps the time coordinate of a difference, prints nothing of HDF5's
// own, and leaves no HDF5 object open.
TEST_F(CompareTest, DanglingDimensionScaleReferencesAreReportedQuietlyAndLeakNothing) {
  RunContent changed;
  changed.history.plant_cure[At(2, 3)] += 1e-3;
  Write(result_, changed);
  DeleteDataset(result_, "/x");
  for (const bool damaged_is_golden : {false, true}) {
    ::testing::internal::CaptureStderr();
    const CompareReport report =
        damaged_is_golden ? CompareRunFiles(result_, golden_) : CompareRunFiles(golden_, result_);
    const std::string printed = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(printed, "");
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0) << "HDF5 objects left open";
    EXPECT_EQ(Item(report, "/x").status,
              damaged_is_golden ? ItemStatus::kMissingInGolden : ItemStatus::kMissingInResult);
    const ItemComparison& cure = Item(report, "/plant/cure");
    EXPECT_EQ(cure.status, ItemStatus::kDiffers);
    ASSERT_TRUE(cure.max_abs_error);
    EXPECT_EQ(cure.max_abs_error->index, (std::vector<std::uint64_t>{2, 3}));
    ASSERT_TRUE(cure.max_abs_error->time_s);
    EXPECT_DOUBLE_EQ(*cure.max_abs_error->time_s, 0.1);
    if (damaged_is_golden) {
      EXPECT_FALSE(cure.max_abs_error->x_m) << "the golden's x scale is gone";
    } else {
      ASSERT_TRUE(cure.max_abs_error->x_m);
      EXPECT_DOUBLE_EQ(*cure.max_abs_error->x_m, 0.35);
    }
  }
}

// Objects and links the golden file does not have are reported: an extra group (even an empty
// one), a soft link, an external link; a link on both sides with another target differs.
TEST_F(CompareTest, ExtraGroupsAndSoftOrExternalLinksAreReported) {
  Write(result_, RunContent{});
  {
    const H5Id file(H5Fopen(result_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose, "opening");
    const H5Id group(H5Gcreate2(file.get(), "/extra", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                     H5Gclose, "creating /extra");
    H5Check(H5Lcreate_soft("/plant/cure", file.get(), "/plant/alias", H5P_DEFAULT, H5P_DEFAULT),
            "soft link");
    H5Check(H5Lcreate_soft("/plant/cure", file.get(), "/both", H5P_DEFAULT, H5P_DEFAULT),
            "soft link");
    H5Check(
        H5Lcreate_external("other.h5", "/data", file.get(), "/outside", H5P_DEFAULT, H5P_DEFAULT),
        "external link");
  }
  {
    const H5Id file(H5Fopen(golden_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose, "opening");
    H5Check(H5Lcreate_soft("/plant/temperature", file.get(), "/both", H5P_DEFAULT, H5P_DEFAULT),
            "soft link");
  }
  const CompareReport report = CompareRunFiles(golden_, result_);
  EXPECT_TRUE(report.Differs());
  EXPECT_EQ(Item(report, "/extra").status, ItemStatus::kMissingInGolden);
  EXPECT_EQ(Item(report, "/extra").result_type, "group");
  EXPECT_EQ(Item(report, "/plant/alias").status, ItemStatus::kMissingInGolden);
  EXPECT_EQ(Item(report, "/plant/alias").result_type, "soft link to /plant/cure");
  EXPECT_EQ(Item(report, "/outside").result_type, "external link to other.h5:/data");
  EXPECT_EQ(Item(report, "/both").status, ItemStatus::kTypeMismatch);
  EXPECT_EQ(Item(report, "/plant/cure").status, ItemStatus::kWithinTolerance);
  for (const ItemComparison& item : report.items) {
    EXPECT_NE(item.path, "/plant") << "groups on both sides are not items";
  }
  const std::string table = FormatCompareTable(report);
  EXPECT_NE(table.find("not in golden (result: group)\n"), std::string::npos) << table;
  EXPECT_NE(table.find("not in golden (result: soft link to /plant/cure)\n"), std::string::npos)
      << table;
  EXPECT_NE(table.find("golden soft link to /plant/temperature, result soft link to /plant/cure"),
            std::string::npos)
      << table;
  const std::string json = FormatCompareJson(report);
  EXPECT_NE(json.find("{\"path\": \"/extra\", \"kind\": \"group\", \"status\": "
                      "\"missing_in_golden\""),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("{\"path\": \"/outside\", \"kind\": \"link\""), std::string::npos) << json;
}

// A dataset of several blocks (2^20 values each) is compared whole: every element counted, the
// extremes found in the last block, where they are.
TEST_F(CompareTest, LargeDatasetsAreComparedBlockByBlockEveryElementCounted) {
  const fs::path big_golden = dir_ / "big-golden.h5";
  const fs::path big_result = dir_ / "big-result.h5";
  const std::size_t rows = 2600;
  const std::size_t columns = 1000;  // 2.6 M values: three blocks
  std::vector<double> values(rows * columns);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = 0.5 + 1e-6 * static_cast<double>(i);
  const auto write = [&](const fs::path& path, const std::vector<double>& data) {
    const H5Id file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                    "creating");
    const hsize_t dims[2] = {rows, columns};
    const hsize_t chunk[2] = {16, 1000};
    const H5Id space(H5Screate_simple(2, dims, nullptr), H5Sclose, "dataspace");
    const H5Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "dcpl");
    H5Check(H5Pset_chunk(dcpl.get(), 2, chunk), "chunk");
    H5Check(H5Pset_deflate(dcpl.get(), 1), "deflate");
    const H5Id dataset(H5Dcreate2(file.get(), "/frame", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                  dcpl.get(), H5P_DEFAULT),
                       H5Dclose, "creating /frame");
    H5Check(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
            "writing /frame");
  };
  write(big_golden, values);
  values[(rows - 1) * columns + 7] += 1.0;  // in the last block: the largest absolute error
  values[1] *= 1.9;                         // in the first: the largest relative error
  write(big_result, values);
  const CompareReport report = CompareRunFiles(big_golden.string(), big_result.string());
  const ItemComparison& frame = Item(report, "/frame");
  EXPECT_EQ(frame.count, rows * columns);
  EXPECT_EQ(frame.failing, 2u);
  ASSERT_TRUE(frame.max_abs_error);
  EXPECT_EQ(frame.max_abs_error->index, (std::vector<std::uint64_t>{rows - 1, 7}));
  EXPECT_NEAR(frame.max_abs_error->error, 1.0, 1e-12);
  ASSERT_TRUE(frame.max_rel_error);
  EXPECT_EQ(frame.max_rel_error->index, (std::vector<std::uint64_t>{0, 1}));
  EXPECT_NEAR(frame.max_rel_error->error, 0.9, 1e-12);
}

}  // namespace
}  // namespace curesim::io
