// The tolerance file of `curesim compare` (tolerances.hpp): a mapping from absolute paths to
// {rtol, atol}, read with the same strict reader as a scenario.
#include "curesim/config/tolerances.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "curesim/common/files.hpp"
#include "document.hpp"
#include "reader.hpp"

namespace curesim::config {

namespace {

// Whether `entries[i]` names a path of its own, absolutely, with a mapping as its value; reports
// why not.
bool IsToleranceEntry(const std::vector<Entry>& entries, std::size_t i, Diagnostics& diagnostics) {
  const Entry& entry = entries[i];
  if (!entry.key_is_scalar) {
    diagnostics.Add(entry.key_origin, "", "keys must be plain strings");
    return false;
  }
  const Entry* first = nullptr;
  for (std::size_t j = 0; j < i && first == nullptr; ++j) {
    if (entries[j].key_is_scalar && entries[j].key == entry.key) first = &entries[j];
  }
  if (first != nullptr) {
    diagnostics.Add(entry.key_origin, entry.key,
                    "duplicate path; first given at " + Position(first->key_origin));
    return false;
  }
  if (!entry.key.starts_with('/')) {
    diagnostics.Add(entry.key_origin, entry.key,
                    "expected an absolute path: a dataset or group (/plant/cure, /plant), an "
                    "attribute (/metrics@energy) or / for everything");
    return false;
  }
  if (entry.value.kind != Node::Kind::kMapping) {
    diagnostics.Add(entry.value.origin, entry.key,
                    "expected a mapping {rtol: R, atol: A}, got " + Describe(entry.value));
    return false;
  }
  return true;
}

// `{rtol: R, atol: A}` of one path; either may be omitted, not both.
ToleranceOverride ReadToleranceOverride(const Entry& entry, ReadContext& context) {
  // NaN marks "not given": Reader assigns only valid values, and valid values are finite.
  double rtol = std::numeric_limits<double>::quiet_NaN();
  double atol = std::numeric_limits<double>::quiet_NaN();
  Reader reader(entry.value, entry.key, context);
  reader.Number("rtol", rtol, NonNegative(), "relative tolerance");
  reader.Number("atol", atol, NonNegative(), "absolute tolerance");
  reader.Finish();
  ToleranceOverride out;
  if (!std::isnan(rtol)) out.rtol = rtol;
  if (!std::isnan(atol)) out.atol = atol;
  if (entry.value.entries.empty()) {
    context.diagnostics.Add(entry.value.origin, entry.key, "give rtol, atol or both");
  }
  return out;
}

}  // namespace

ToleranceTable LoadToleranceText(const std::string& text, const std::string& file_name) {
  Diagnostics diagnostics(file_name);
  const Node root = ParseDocument(text, TextSource{}, Origin{0, 1, 1}, diagnostics, "");
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());
  ToleranceTable table;
  if (root.kind == Node::Kind::kNull) return table;  // an empty file (or only comments)
  if (root.kind != Node::Kind::kMapping) {
    diagnostics.Add(root.origin, "",
                    "expected a mapping of paths to {rtol, atol}, got " + Describe(root));
    throw InputError(diagnostics.Sorted());
  }
  ReadContext context{diagnostics, {}};
  for (std::size_t i = 0; i < root.entries.size(); ++i) {
    if (!IsToleranceEntry(root.entries, i, diagnostics)) continue;
    table[root.entries[i].key] = ReadToleranceOverride(root.entries[i], context);
  }
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());
  return table;
}

ToleranceTable LoadToleranceFile(const std::string& path) {
  return LoadToleranceText(common::ReadInputFile(path, "tolerance file"), path);
}

}  // namespace curesim::config
