// The human report of `curesim compare` (compare.hpp, FormatCompareTable).

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "curesim/io/compare.hpp"

namespace curesim::io {
namespace {

using Rows = std::vector<std::vector<std::string>>;

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string Shape(const std::vector<std::uint64_t>& shape) {
  if (shape.empty()) return "scalar";
  std::string out;
  for (std::uint64_t d : shape) out += (out.empty() ? "" : " x ") + std::to_string(d);
  return out;
}

std::string Where(const ValueLocation& l) {
  std::string out;
  if (l.time_s) out += "t=" + Format("%.6g", *l.time_s) + " s";
  if (l.x_m) out += (out.empty() ? "" : ", ") + std::string("x=") + Format("%.6g", *l.x_m) + " m";
  if (l.y_m) out += (out.empty() ? "" : ", ") + std::string("y=") + Format("%.6g", *l.y_m) + " m";
  if (out.empty() && !l.index.empty()) {
    for (std::uint64_t i : l.index) out += (out.empty() ? "[" : ", ") + std::to_string(i);
    out += "]";
  }
  return out;
}

std::string Error(const std::optional<ValueLocation>& l) {
  if (!l) return "0";
  const std::string where = Where(*l);
  return Format("%.3g", l->error) + (where.empty() ? "" : " at " + where);
}

std::string PadRight(std::string text, std::size_t width) {
  if (text.size() < width) text.append(width - text.size(), ' ');
  return text;
}

std::string Table(const Rows& rows) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    widths.resize(std::max(widths.size(), row.size()));
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += c + 1 < row.size() ? PadRight(row[c], widths[c] + 2) : row[c];
    }
    out += line + "\n";
  }
  return out;
}

std::string LevelName(const std::optional<std::string>& level) {
  return level ? "`" + *level + "`" : "not recorded";
}

// A line when the files were written at two output levels: most of what differs is then what one
// level writes and the other does not.
std::string LevelNote(const CompareReport& report) {
  if (report.golden_level == report.result_level) return "";
  return "levels  the files were written at different output levels (golden " +
         LevelName(report.golden_level) + ", result " + LevelName(report.result_level) +
         "): the items one level writes and the other does not are MISSING or EXTRA below\n";
}

std::string Header(const CompareReport& report) {
  return "golden  " + report.golden_path + "\nresult  " + report.result_path +
         "\npass    |r - g| <= atol + rtol*|g|, rtol and atol per item below (rtol " +
         Format("%g", report.defaults.rtol) + ", atol " + Format("%g", report.defaults.atol) +
         " where no tolerance entry applies)\n" + LevelNote(report);
}

// MISSING, EXTRA, SHAPE and DTYPE lines; empty when the structures agree.
std::string StructureSection(const CompareReport& report) {
  Rows structure;
  for (const ItemComparison& item : report.items) {
    // A group or a link has a type (`group`, `soft link to /x`) and no shape.
    const bool shaped = item.object_type.empty();
    std::string golden = item.golden_type;
    std::string result = item.result_type;
    if (shaped) {
      golden.append(" ").append(Shape(item.golden_shape));
      result.append(" ").append(Shape(item.result_shape));
    }
    switch (item.status) {
      case ItemStatus::kMissingInResult:
        structure.push_back({"MISSING", item.path, "in result (golden: " + golden + ")"});
        break;
      case ItemStatus::kMissingInGolden:
        structure.push_back({"EXTRA", item.path, "not in golden (result: " + result + ")"});
        break;
      case ItemStatus::kShapeMismatch:
      case ItemStatus::kTypeMismatch:
        structure.push_back({item.status == ItemStatus::kShapeMismatch ? "SHAPE" : "DTYPE",
                             item.path, "golden " + golden + ", result " + result});
        break;
      default:
        break;
    }
  }
  return structure.empty() ? "" : "\nstructure\n" + Table(structure);
}

// `21 of 61 (34.4%)`, and the non-finite failures with the first of them.
std::string Failing(const ItemComparison& item) {
  std::string failing = std::to_string(item.failing) + " of " + std::to_string(item.count);
  if (item.failing > 0) failing += " (" + Format("%.3g", 100.0 * item.FailingFraction()) + "%)";
  if (item.nonfinite_failing > 0) {
    failing += ", " + std::to_string(item.nonfinite_failing) + " non-finite, first at " +
               Where(*item.first_nonfinite_failure) + ": golden " +
               Format("%g", item.first_nonfinite_failure->golden) + ", result " +
               Format("%g", item.first_nonfinite_failure->result);
  }
  return failing;
}

// The table of numeric items, the differing strings, the count of equal strings, what was
// ignored and the unused tolerance entries.
std::string ValuesSection(const CompareReport& report) {
  Rows numbers{{"status", "item", "failing", "max abs error", "max rel error", "rtol", "atol"}};
  Rows strings;
  std::size_t equal_strings = 0;
  std::string ignored;
  for (const ItemComparison& item : report.items) {
    if (item.status == ItemStatus::kIgnored) {
      ignored += (ignored.empty() ? "" : ", ") + item.path;
      continue;
    }
    if ((item.status != ItemStatus::kWithinTolerance && item.status != ItemStatus::kDiffers) ||
        !item.object_type.empty()) {
      continue;  // structure only: in the structure section when it differs
    }
    const std::string status = item.status == ItemStatus::kDiffers ? "DIFFERS" : "ok";
    if (!item.tolerance) {
      if (item.status == ItemStatus::kDiffers) {
        strings.push_back({status, item.path, item.first_difference});
      } else {
        ++equal_strings;
      }
      continue;
    }
    numbers.push_back({status, item.path, Failing(item), Error(item.max_abs_error),
                       Error(item.max_rel_error), Format("%g", item.tolerance->rtol),
                       Format("%g", item.tolerance->atol)});
  }
  std::string out = "\n";
  out += Table(numbers);
  if (!strings.empty()) out.append("\n").append(Table(strings));
  out.append("\n").append(std::to_string(equal_strings)).append(" string items equal\n");
  if (!ignored.empty()) out += "ignored (provenance, timing): " + ignored + "\n";
  for (const std::string& path : report.unused_tolerances) {
    out += "note: tolerance entry " + path + " matches no numeric item\n";
  }
  return out;
}

std::string Verdict(const CompareReport& report) {
  const std::size_t differing = report.DifferingCount();
  if (differing == 0) {
    return "\nwithin tolerance: " + std::to_string(report.items.size()) + " items\n";
  }
  std::string names;
  for (const ItemComparison& item : report.items) {
    if (!item.Passed()) names += (names.empty() ? "" : ", ") + item.path;
  }
  return "\nDIFFERS: " + std::to_string(differing) + " of " + std::to_string(report.items.size()) +
         " items: " + names + "\n";
}

}  // namespace

std::string FormatCompareTable(const CompareReport& report) {
  return Header(report) + StructureSection(report) + ValuesSection(report) + Verdict(report);
}

}  // namespace curesim::io
