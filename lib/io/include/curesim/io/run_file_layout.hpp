#pragma once
// The layout of a run file, in one place: every group, dataset and attribute with its
// dimensions, element type, units and meaning, in the order the writer creates them.
//
// - The writer (run_file.cpp) walks these tables: it creates the groups in this order, writes
//   each group's attributes and datasets, takes each dataset's values through `values`, and
//   checks their count against `dims` before it opens the file.
// - tests/io/run_file_layout_test.cpp checks a written file against them, both ways.
// - `curesim layout` prints them as the Markdown tables between the "run-file layout" markers of
//   README.md and docs/interfaces.md; a test checks the committed copies are current, and
//   scripts/check_layout.py reads its layout from the one in docs/interfaces.md.
//
// Datasets are row-major with time first: K control steps (/time), N cells (/x). /time and /x
// are dimension scales attached to every dataset along those dimensions; every dataset has a
// `units` attribute. Numbers are little-endian; strings are variable-length UTF-8.
//
// A panel with cells across (target.cells_across > 1) has a dimension y too (/y, the row
// centres): every field over x is then over (y, x), a history (time, y, x), and the items marked
// `panel_only` (the source's y, the path's arc length) are written. A strip's file has neither.
//
// With `output.frame_interval` k > 1 the (time, x) histories keep every k-th control step and the
// last: their first dimension is then frame_time, whose scale /frame_time holds those steps'
// times (written only then, `subsampled_only`).
//
// Each item says at which output levels (config::OutputLevel, `output.level`) it is written, and
// a file holds exactly the items of its level (recorded in the root attribute `output_level`):
// a group is created when one of its items is written. `final` keeps the last record of each
// (time, x) history as its own dataset over x (/plant/final_cure is /plant/cure[K-1]), so that a
// reader of the full file's name never gets the wrong dimensions from a final file.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "curesim/config/scenario.hpp"

namespace curesim::io {

struct RunFileContent;  // run_file.hpp

// kX: over the cells, (x) on a strip and (y, x) on a panel; kXAxis, kY: the axes themselves.
// kFrameTime: the axis /frame_time itself.
enum class Dims { kScalar, kX, kXAxis, kY, kTime, kFrameTime, kTimeX };
enum class ElementType { kFloat64, kFloat32, kInt32, kInt64, kString };

// The output levels an item is written at, one bit per config::OutputLevel.
using LevelSet = unsigned;
inline constexpr LevelSet kAtFull = 1u << 0;
inline constexpr LevelSet kAtFinal = 1u << 1;
inline constexpr LevelSet kAtMetrics = 1u << 2;
inline constexpr LevelSet kAtEveryLevel = kAtFull | kAtFinal | kAtMetrics;
inline constexpr config::OutputLevel kOutputLevels[] = {
    config::OutputLevel::kFull, config::OutputLevel::kFinal, config::OutputLevel::kMetrics};

bool WrittenAt(LevelSet levels, config::OutputLevel level);

// "full", "final", "metrics": as `output.level` and the root attribute `output_level` name them.
std::string_view ToString(config::OutputLevel level);

// What shapes a file's datasets besides its level: a panel with cells across, and (time, x)
// histories on their own time axis.
struct FileForm {
  bool panel = false;
  bool frames_subsampled = false;
};

// "time", "x": the names of the dimensions, which are also the names of their scales (/time, /x).
// On a panel, x stands for (y, x); with the frames subsampled, the time of a (time, x) history is
// frame_time.
std::vector<std::string_view> DimNames(Dims dims, FileForm form = {});

// "float64", "float32", "int32", "int64", "string": as `curesim compare` names them.
std::string_view ToString(ElementType type);

// Row-major numbers of the dataset's element type, or the text of a scalar string.
using DatasetValues = std::variant<std::span<const double>, std::span<const int>, std::string_view>;
using AttributeValue = std::variant<std::string_view, std::int64_t>;

struct GroupLayout {
  std::string_view path;  // "/" first
  std::string_view content;
};

struct DatasetLayout {
  std::string_view path;
  Dims dims;
  ElementType type;        // in memory, and in the file unless `camera_frames`
  std::string_view units;  // the `units` attribute; empty where the values are not a quantity
  LevelSet levels;
  std::string_view content;
  DatasetValues (*values)(const RunFileContent& content);
  bool camera_frames = false;    // stored as `output.frames` says (float64 or float32)
  bool panel_only = false;       // written for a panel with cells across only
  bool subsampled_only = false;  // written when the (time, x) histories are subsampled only
};

// Whether `d` is in a file of `level` and `form`.
bool DatasetWritten(const DatasetLayout& d, config::OutputLevel level, FileForm form);

// The element type of `d` in a file written with `frames`.
ElementType StoredType(const DatasetLayout& d, config::FramePrecision frames);

// The name of the attribute entry that stands for one float64 attribute per metric.
inline constexpr std::string_view kEachMetric = "*";

struct AttributeLayout {
  std::string_view object;  // the group that holds it
  std::string_view name;    // or kEachMetric
  ElementType type;
  LevelSet levels;
  std::string_view content;
  AttributeValue (*value)(const RunFileContent& content);  // null for kEachMetric
};

std::span<const GroupLayout> RunFileGroups();
std::span<const DatasetLayout> RunFileDatasets();
std::span<const AttributeLayout> RunFileAttributes();

// Whether a file of `level` holds the group: "/" always, any other when one of its datasets or
// attributes is written at that level.
bool GroupWrittenAt(const GroupLayout& group, config::OutputLevel level);

// The tables as Markdown, between the begin and end markers that the docs carry.
std::string FormatRunFileLayoutMarkdown();
inline constexpr std::string_view kLayoutBeginMarker =
    "<!-- run-file layout: generated by `curesim layout`, do not edit -->";
inline constexpr std::string_view kLayoutEndMarker = "<!-- end of run-file layout -->";

}  // namespace curesim::io
