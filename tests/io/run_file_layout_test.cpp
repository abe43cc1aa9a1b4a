// The run-file layout table (run_file_layout.hpp) against a written file, both ways, at every
// output level and frame precision, and the docs that carry its Markdown form against the table.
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
constexpr std::size_t kRows = 2;  // of a panel

constexpr std::size_t kFrames = 2;  // of a history that keeps every third record and the last

// A strip's history, or a panel's of kRows rows of kCells; `subsampled`: the (time, x) arrays keep
// records 0 and 3 (output.frame_interval = 3).
loop::RunHistory MakeHistory(bool panel, bool subsampled) {
  loop::RunHistory h;
  h.x = Eigen::VectorXd::LinSpaced(kCells, 0.05, 0.25);
  if (panel) h.y = Eigen::VectorXd::LinSpaced(kRows, 0.1, 0.3);
  const std::size_t cells = kCells * (panel ? kRows : 1);
  h.absorption = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(cells));
  h.time = {0.0, 0.05, 0.1, 0.15};
  h.position = h.velocity = h.power = h.solve_time = h.solver_cost = h.time;
  h.position_y = h.arc_length = h.time;
  h.estimate_thermal_gain = h.estimate_thermal_gain_std = h.time;
  for (std::vector<double>* frames :
       {&h.plant_cure, &h.plant_temperature, &h.sensor_temperature, &h.estimate_cure,
        &h.estimate_absorption, &h.estimate_cure_std, &h.estimate_absorption_std}) {
    frames->assign((subsampled ? kFrames : kSteps) * cells, 0.5);
  }
  if (subsampled) {
    h.frame_interval = 3;
    h.frame_time = {0.0, 0.15};
  }
  h.solver_status.assign(kSteps, 0);
  h.solver_iterations.assign(kSteps, 2);
  return h;
}

const std::map<std::string, double> kMetrics{{"cure_mean", 0.5}, {"energy", 9.0}};

std::vector<hsize_t> Extents(Dims dims, FileForm form) {
  std::vector<hsize_t> out;
  for (std::string_view name : DimNames(dims, form)) {
    out.push_back(name == "time"         ? kSteps
                  : name == "frame_time" ? kFrames
                  : name == "y"          ? kRows
                                         : kCells);
  }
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
    case ElementType::kFloat32:
      EXPECT_EQ(type.type_class, H5T_FLOAT);
      EXPECT_EQ(type.size, expected == ElementType::kFloat64 ? 8u : 4u);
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

struct Format {
  config::OutputLevel level;
  config::FramePrecision frames;
  bool panel = false;
  bool subsampled = false;
};

std::string FormatName(const ::testing::TestParamInfo<Format>& info) {
  return std::string(ToString(info.param.level)) +
         (info.param.frames == config::FramePrecision::kFloat32 ? "Float32Frames" : "") +
         (info.param.panel ? "Panel" : "") + (info.param.subsampled ? "Subsampled" : "");
}

// The current test's name as one file name (a parameterised test's holds a '/').
std::string TestName() {
  std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::replace(name.begin(), name.end(), '/', '-');
  return name;
}

// A file of each level (and one with float32 frames) against the table's entries of that level.
class RunFileLayout : public ::testing::TestWithParam<Format> {
 protected:
  void SetUp() override {
    WriteRunFile(path_, RunFileContent{history_, kMetrics, "name: layout\n", provenance_, level(),
                                       GetParam().frames});
  }
  config::OutputLevel level() const { return GetParam().level; }
  FileForm form() const { return {GetParam().panel, GetParam().subsampled}; }

  const loop::RunHistory history_ = MakeHistory(GetParam().panel, GetParam().subsampled);
  const Provenance provenance_;
  const testing::TestDirectory directory_{"layout-" + TestName()};
  const std::string path_ = (directory_.path() / "run.h5").string();
};

INSTANTIATE_TEST_SUITE_P(
    Levels, RunFileLayout,
    ::testing::Values(
        Format{config::OutputLevel::kFull, config::FramePrecision::kFloat64},
        Format{config::OutputLevel::kFinal, config::FramePrecision::kFloat64},
        Format{config::OutputLevel::kMetrics, config::FramePrecision::kFloat64},
        Format{config::OutputLevel::kFull, config::FramePrecision::kFloat32},
        Format{config::OutputLevel::kFinal, config::FramePrecision::kFloat32},
        Format{config::OutputLevel::kFull, config::FramePrecision::kFloat64, true},
        Format{config::OutputLevel::kFinal, config::FramePrecision::kFloat64, true},
        Format{config::OutputLevel::kFull, config::FramePrecision::kFloat64, false, true},
        Format{config::OutputLevel::kFull, config::FramePrecision::kFloat32, true, true}),
    FormatName);

TEST_P(RunFileLayout, TheFileHoldsExactlyTheDatasetsOfItsLevel) {
  const H5Reader file(path_);
  std::vector<std::string> table_paths;
  for (const DatasetLayout& d : RunFileDatasets()) {
    if (DatasetWritten(d, level(), form())) table_paths.emplace_back(d.path);
  }
  std::sort(table_paths.begin(), table_paths.end());
  EXPECT_EQ(file.ListDatasets(), table_paths);
  EXPECT_EQ(file.ReadStringAttribute("/", "output_level"), ToString(level()));
}

TEST_P(RunFileLayout, EveryDatasetHasTheTablesDimsTypeUnitsAndScales) {
  const H5Reader file(path_);
  for (const DatasetLayout& d : RunFileDatasets()) {
    if (!DatasetWritten(d, level(), form())) continue;
    const std::string path(d.path);
    SCOPED_TRACE(path);
    ASSERT_TRUE(file.Exists(path));
    EXPECT_EQ(ShapeOf(file, path), Extents(d.dims, form()));
    ExpectType(file.DatasetType(path), StoredType(d, GetParam().frames));
    EXPECT_EQ(file.ReadStringAttribute(path, "units"), d.units);
    const std::vector<std::string_view> names = DimNames(d.dims, form());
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

TEST_P(RunFileLayout, GroupsAndAttributesAreTheTablesAtItsLevel) {
  const H5Reader file(path_);
  std::set<std::string> all_groups, objects;
  for (const GroupLayout& g : RunFileGroups()) {
    all_groups.emplace(g.path);
    if (GroupWrittenAt(g, level())) objects.emplace(g.path);
  }
  for (const DatasetLayout& d : RunFileDatasets()) {
    const std::string path(d.path);
    EXPECT_TRUE(all_groups.contains(path.substr(0, std::max<std::size_t>(1, path.rfind('/')))))
        << path << " is in no group of the table, so the writer would skip it";
  }
  // The groups of the file are those of its level, and no other.
  for (const std::string& group : all_groups) {
    EXPECT_EQ(group == "/" || file.Exists(group), objects.contains(group)) << group;
  }
  std::map<std::string, std::vector<std::string>> names;
  for (const AttributeLayout& a : RunFileAttributes()) {
    EXPECT_TRUE(all_groups.contains(std::string(a.object))) << a.object;
    if (!WrittenAt(a.levels, level())) continue;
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
  const loop::RunHistory history = MakeHistory(false, false);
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
      case ElementType::kFloat32:
        ADD_FAILURE() << "float32 is a stored type (output.frames), not one of the values";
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

TEST(RunFileLayoutTable, EveryLevelWritesEveryAttributeAndTheInputAndFinalTheLastRecords) {
  std::map<config::OutputLevel, std::set<std::string>> items;
  for (const config::OutputLevel level : kOutputLevels) {
    for (const DatasetLayout& d : RunFileDatasets()) {
      if (DatasetWritten(d, level, {})) items[level].emplace(d.path);
    }
    for (const AttributeLayout& a : RunFileAttributes()) {
      const std::string path = std::string(a.object) + "@" + std::string(a.name);
      EXPECT_TRUE(WrittenAt(a.levels, level)) << path << ": attributes are written at every level";
    }
    EXPECT_TRUE(items[level].contains("/input/scenario")) << ToString(level);
  }
  EXPECT_EQ(items[config::OutputLevel::kMetrics], std::set<std::string>{"/input/scenario"});
  // Final: every (time) history and no (time, x) one, whose last records it holds instead.
  for (const DatasetLayout& d : RunFileDatasets()) {
    const std::string path(d.path);
    SCOPED_TRACE(path);
    const bool final_level = WrittenAt(d.levels, config::OutputLevel::kFinal);
    if (d.dims == Dims::kTimeX) {
      EXPECT_FALSE(final_level);
      const std::size_t slash = path.rfind('/');
      const std::string last = path.substr(0, slash + 1) + "final_" + path.substr(slash + 1);
      EXPECT_TRUE(items[config::OutputLevel::kFinal].contains(last)) << last;
    }
    if (d.dims == Dims::kTime) {
      EXPECT_TRUE(final_level);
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
