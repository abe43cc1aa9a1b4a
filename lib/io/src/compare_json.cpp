// The JSON report of `curesim compare` (compare.hpp, FormatCompareJson; the schema is in the
// README). The document is built as an nlohmann::ordered_json, which keeps the schema's field
// order and escapes strings. It is printed by Print below rather than by json::dump, because the
// stable output predates this code and dump cannot reproduce it: one line per top-level field and
// per item, ", " and ": " between the parts of an item, and doubles in their shortest round-trip
// form (dump writes 7 as 7.0 and 1e15 as 1000000000000000.0).

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "curesim/common/text.hpp"
#include "curesim/io/compare.hpp"

namespace curesim::io {
namespace {

using Json = nlohmann::ordered_json;

// JSON has no NaN or infinity: those are written as the strings "nan", "inf", "-inf".
Json Number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

Json Optional(const std::optional<double>& value) { return value ? Number(*value) : Json(); }

Json Location(const std::optional<ValueLocation>& l) {
  if (!l) return nullptr;
  Json out = {{"value", Number(l->error)},   {"index", l->index},
              {"time", Optional(l->time_s)}, {"x", Optional(l->x_m)},
              {"golden", Number(l->golden)}, {"result", Number(l->result)}};
  if (l->y_m) out["y"] = Number(*l->y_m);  // a panel's file
  return out;
}

Json ToleranceJson(const config::Tolerance& t) {
  return {{"rtol", Number(t.rtol)}, {"atol", Number(t.atol)}};
}

// A side's dtype or shape: null where the item is absent on that side.
Json OrNull(bool present, Json value) { return present ? std::move(value) : Json(); }

Json ItemJson(const ItemComparison& item) {
  const bool in_golden = !item.golden_type.empty();
  const bool in_result = !item.result_type.empty();
  Json out;
  out["path"] = item.path;
  out["kind"] = item.is_attribute          ? "attribute"
                : item.object_type.empty() ? "dataset"
                                           : item.object_type;
  out["status"] = ToString(item.status);
  out["dtype"] = {{"golden", OrNull(in_golden, item.golden_type)},
                  {"result", OrNull(in_result, item.result_type)}};
  out["shape"] = {{"golden", OrNull(in_golden, item.golden_shape)},
                  {"result", OrNull(in_result, item.result_shape)}};
  out["tolerance"] = item.tolerance ? ToleranceJson(*item.tolerance) : Json();
  out["count"] = item.count;
  out["failing"] = item.failing;
  out["failing_fraction"] = Number(item.FailingFraction());
  out["nonfinite_failing"] = item.nonfinite_failing;
  out["max_abs_error"] = Location(item.max_abs_error);
  out["max_rel_error"] = Location(item.max_rel_error);
  out["first_nonfinite_failure"] = Location(item.first_nonfinite_failure);
  out["first_difference"] = OrNull(!item.first_difference.empty(), item.first_difference);
  return out;
}

Json ReportJson(const CompareReport& report) {
  Json out;
  out["format"] = "curesim-compare";
  out["version"] = 1;
  out["golden"] = report.golden_path;
  out["result"] = report.result_path;
  out["verdict"] = report.Differs() ? "differs" : "within_tolerance";
  out["output_level"] = {
      {"golden", report.golden_level ? Json(*report.golden_level) : Json(nullptr)},
      {"result", report.result_level ? Json(*report.result_level) : Json(nullptr)}};
  out["default_tolerance"] = ToleranceJson(report.defaults);
  out["items_compared"] = report.items.size();
  out["items_differing"] = report.DifferingCount();
  out["items"] = Json::array();
  for (const ItemComparison& item : report.items) out["items"].push_back(ItemJson(item));
  out["unused_tolerances"] = report.unused_tolerances;
  return out;
}

// On one line: `{"a": 1, "b": [2, 3]}`. Strings are escaped by nlohmann; bytes that are not
// UTF-8 (a string from a file of another writer) become U+FFFD, so the output is always JSON.
std::string Inline(const Json& value) {
  std::string out;
  const auto join = [&](const auto& each) {
    bool first = true;
    for (auto it = value.begin(); it != value.end(); ++it) {
      out += first ? "" : ", ";
      first = false;
      each(it);
    }
  };
  switch (value.type()) {
    case Json::value_t::object:
      out += "{";
      join([&](const auto& it) { out += Json(it.key()).dump() + ": " + Inline(it.value()); });
      return out + "}";
    case Json::value_t::array:
      out += "[";
      join([&](const auto& it) { out += Inline(*it); });
      return out + "]";
    case Json::value_t::number_float:
      return common::ShortestText(value.get<double>());
    default:
      return value.dump(-1, ' ', false, Json::error_handler_t::replace);
  }
}

// One top-level field per line, and the items one per line below "items".
std::string Print(const Json& report) {
  std::string out = "{";
  bool first = true;
  for (const auto& [key, value] : report.items()) {
    out += std::string(first ? "\n" : ",\n") + "  " + Json(key).dump() + ": ";
    first = false;
    if (key != "items") {
      out += Inline(value);
      continue;
    }
    out += "[";
    for (std::size_t i = 0; i < value.size(); ++i) {
      out += std::string(i > 0 ? ",\n" : "\n") + "    " + Inline(value[i]);
    }
    out += "\n  ]";
  }
  return out + "\n}\n";
}

}  // namespace

std::string FormatCompareJson(const CompareReport& report) { return Print(ReportJson(report)); }

}  // namespace curesim::io
