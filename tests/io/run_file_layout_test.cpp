// The run-file layout table (run_file_layout.hpp) against a written file, both ways, and the
// docs that carry its Markdown form against the table.
#include "curesim/io/run_file_layout.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "curesim/io/run_file.hpp"
#include "support/hdf5_reader.hpp"
#include "support/test_directory.hpp"

namespace curesim::io {
namespace {

using support::H5Reader;

constexpr std::size_t kSteps = 4;
constexpr std::size_t kCells = 3;

loop::RunHistory MakeHistory() {
  loop::RunHistory h;
  h.x = Eigen::VectorXd::LinSpaced(kCells, 0.05, 0.25);
  h.absorption = Eigen::VectorXd::Ones(kCells);
  h.time = {0.0, 0.05, 0.1, 0.15};
  h.position = h.velocity = h.power = h.solve_time = h.solver_cost = h.time;
  h.estimate_thermal_gain = h.estimate_thermal_gain_std = h.time;
  for (std::vector<double>* frames :
       {&h.plant_cure, &h.plant_temperature, &h.sensor_temperature, &h.estimate_cure,
        &h.estimate_absorption, &h.estimate_cure_std, &h.estimate_absorption_std}) {
    frames->assign(kSteps * kCells, 0.5);
  }
  h.solver_status.assign(kSteps, 0);
  h.solver_iterations.assign(kSteps, 2);
  return h;
}

const std::map<std::string, double> kMetrics{{"cure_mean", 0.5}, {"energy", 9.0}};

std::vector<hsize_t> Extents(Dims dims) {
  std::vector<hsize_t> out;
  for (std::string_view name : DimNames(dims)) out.push_back(name == "time" ? kSteps : kCells);
  return out;
}

std::vector<hsize_t> ShapeOf(const H5Reader& file, const std::string& path) {
  const support::H5Id dataset = file.OpenDataset(path);
  const support::H5Id space(H5Dget_space(dataset.get()), H5Sclose, "dataspace of " + path);
  std::vector<hsize_t> shape(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
  H5Sget_simple_extent_dims(space.get(), shape.data(), nullptr);
  return shape;
}

void ExpectType(const H5Reader::TypeInfo& type, ElementType expected) {
  switch (expected) {
    case ElementType::kFloat64:
      EXPECT_EQ(type.type_class, H5T_FLOAT);
      EXPECT_EQ(type.size, 8u);
      break;
    case ElementType::kInt32:
    case ElementType::kInt64:
      EXPECT_EQ(type.type_class, H5T_INTEGER);
      EXPECT_EQ(type.size, expected == ElementType::kInt32 ? 4u : 8u);
      EXPECT_EQ(type.sign, H5T_SGN_2);
      break;
    case ElementType::kString:
      EXPECT_EQ(type.type_class, H5T_STRING);
      break;
  }
}

class RunFileLayout : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteRunFile(path_, RunFileContent{history_, kMetrics, "name: layout\n", provenance_});
  }

  const loop::RunHistory history_ = MakeHistory();
  const Provenance provenance_;
  const testing::TestDirectory directory_{
      std::string("layout-") + ::testing::UnitTest::GetInstance()->current_test_info()->name()};
  const std::string path_ = (directory_.path() / "run.h5").string();
};

TEST_F(RunFileLayout, EveryDatasetOfTheFileIsInTheTableAndEveryEntryInTheFile) {
  const H5Reader file(path_);
  std::vector<std::string> table_paths;
  for (const DatasetLayout& d : RunFileDatasets()) table_paths.emplace_back(d.path);
  std::sort(table_paths.begin(), table_paths.end());
  EXPECT_EQ(file.ListDatasets(), table_paths);
}

TEST_F(RunFileLayout, EveryDatasetHasTheTablesDimsTypeUnitsAndScales) {
  const H5Reader file(path_);
  for (const DatasetLayout& d : RunFileDatasets()) {
    const std::string path(d.path);
    SCOPED_TRACE(path);
    ASSERT_TRUE(file.Exists(path));
    EXPECT_EQ(ShapeOf(file, path), Extents(d.dims));
    ExpectType(file.DatasetType(path), d.type);
    EXPECT_EQ(file.ReadStringAttribute(path, "units"), d.units);
    const std::vector<std::string_view> names = DimNames(d.dims);
    if (names.size() == 1 && path == std::string("/").append(names[0])) {
      EXPECT_TRUE(file.IsScale(path));
      EXPECT_EQ(file.ScaleName(path), names[0]);
      continue;
    }
    for (unsigned dimension = 0; dimension < names.size(); ++dimension) {
      EXPECT_TRUE(file.IsAttached(path, std::string("/").append(names[dimension]), dimension));
    }
  }
}

TEST_F(RunFileLayout, GroupsAndAttributesAreTheTables) {
  const H5Reader file(path_);
  std::set<std::string> objects;
  for (const GroupLayout& g : RunFileGroups()) objects.emplace(g.path);
  for (const DatasetLayout& d : RunFileDatasets()) {
    const std::string path(d.path);
    EXPECT_TRUE(objects.contains(path.substr(0, std::max<std::size_t>(1, path.rfind('/')))))
        << path << " is in no group of the table, so the writer would skip it";
  }
  std::map<std::string, std::vector<std::string>> names;
  for (const AttributeLayout& a : RunFileAttributes()) {
    EXPECT_TRUE(objects.contains(std::string(a.object))) << a.object;
    if (a.name == kEachMetric) {
      for (const auto& [metric, value] : kMetrics) names[std::string(a.object)].push_back(metric);
    } else {
      names[std::string(a.object)].emplace_back(a.name);
    }
  }
  for (const std::string& object : objects) {
    SCOPED_TRACE(object);
    EXPECT_TRUE(object == "/" || file.Exists(object));
    std::vector<std::string> expected = names[object];
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(file.AttributeNames(object), expected);
  }
}

TEST(RunFileLayoutTable, ValuesHaveTheDeclaredElementType) {
  const loop::RunHistory history = MakeHistory();
  const std::string scenario = "name: layout\n";
  const Provenance provenance;
  const RunFileContent content{history, kMetrics, scenario, provenance};
  for (const DatasetLayout& d : RunFileDatasets()) {
    SCOPED_TRACE(std::string(d.path));
    const DatasetValues values = d.values(content);
    switch (d.type) {
      case ElementType::kFloat64:
        EXPECT_TRUE(std::holds_alternative<std::span<const double>>(values));
        break;
      case ElementType::kInt32:
        EXPECT_TRUE(std::holds_alternative<std::span<const int>>(values));
        break;
      case ElementType::kString:
        EXPECT_TRUE(std::holds_alternative<std::string_view>(values));
        EXPECT_EQ(d.dims, Dims::kScalar);
        break;
      case ElementType::kInt64:
        ADD_FAILURE() << "no int64 dataset is written";
        break;
    }
  }
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(RunFileLayoutTable, DocsCarryTheCurrentTable) {
  const std::string table = FormatRunFileLayoutMarkdown();
  for (const char* doc : {"README.md", "docs/interfaces.md"}) {
    const std::string text = ReadText(std::string(CURESIM_SOURCE_DIR) + "/" + doc);
    EXPECT_NE(text.find(table), std::string::npos)
        << doc << " does not carry the current run-file layout; regenerate it with "
        << "scripts/update-layout-docs.sh BUILD_DIR. Expected:\n"
        << table;
  }
}

}  // namespace
}  // namespace curesim::io
