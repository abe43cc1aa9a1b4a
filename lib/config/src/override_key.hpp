#pragma once
// An override key of a sweep file (`set`, a case, the grid, `sample.draws`): a dotted `--set` key,
// split at its dots with where each part is written, so that the reader reports an unknown part
// at its own column.

#include <optional>
#include <string>

#include "document.hpp"

namespace curesim::config {

struct OverrideKey {
  std::string key;
  Origin origin;
  KeyParts parts;
};

// The key of `entry`, or nothing (and a diagnostic under `where`) when it is empty, holds '=' or
// blanks, has an empty part, or is `seed`, `output` or `output.path`, which a sweep gives
// otherwise.
std::optional<OverrideKey> ReadOverrideKey(const Entry& entry, const std::string& where,
                                           Diagnostics& diagnostics);

}  // namespace curesim::config
