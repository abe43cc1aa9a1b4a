#pragma once
// Every dataset and attribute of an HDF5 file, read whole into memory (read_run_file_items.cpp),
// for the comparison (compare.cpp) to work on without HDF5. Run files are a few MB, so reading
// them whole is simpler than streaming. Internal: not a public header.

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace curesim::io::internal {

enum class ValueKind { kNumeric, kString, kOther };

struct StoredItem {
  ValueKind kind = ValueKind::kOther;
  std::string type_name;  // "float64", "int32", "uint8", "string", "fixed-string(16)", ...
  std::vector<std::uint64_t> shape;
  std::vector<double> numbers;  // numeric items, integers converted (exact up to 2^53)
  std::vector<std::string> strings;
  std::vector<std::string> scales;  // per dimension: the path of the attached dimension scale
};

// (object path, attribute name): datasets have an empty attribute name, so that each object's
// attributes sort right after it.
using ItemKey = std::pair<std::string, std::string>;
using FileItems = std::map<ItemKey, StoredItem>;

// `/plant/cure` for a dataset, OBJECT@NAME (`/metrics@energy`) for an attribute.
inline std::string ItemPath(const ItemKey& key) {
  return key.second.empty() ? key.first : key.first + "@" + key.second;
}

// Reads every item of the file at `path` under the process-wide HDF5 lock. Attributes that are
// neither numbers nor strings (dimension-scale bookkeeping: object references) are left out.
// Throws common::InputError naming the file when it is missing, unreadable or not HDF5.
FileItems ReadRunFileItems(const std::string& path);

}  // namespace curesim::io::internal
