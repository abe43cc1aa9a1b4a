#pragma once
// The items of an HDF5 file for the comparison (read_run_file_items.cpp): every attribute with its
// values, every dataset with its type, shape and scales but not its values, which are read block
// by block (ReadBlock) so that the comparison's memory does not grow with the file, and the
// groups and soft or external links, for the structure. compare.cpp works on these without HDF5.
// Internal: not a public header.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace curesim::io::internal {

enum class ValueKind { kNumeric, kString, kOther };
enum class ObjectKind { kDataset, kAttribute, kGroup, kLink };

struct StoredItem {
  ObjectKind object = ObjectKind::kDataset;
  ValueKind kind = ValueKind::kOther;
  // "float64", "int32", "uint8", "string", "fixed-string(16)", ...; for a group "group", for a
  // link "soft link to /x" or "external link to FILE:/x".
  std::string type_name;
  std::vector<std::uint64_t> shape;
  std::vector<std::uint64_t> chunk;  // datasets stored in chunks: the chunk's extents
  // Attributes only (datasets are read by ReadBlock): numbers, integers converted (exact up to
  // 2^53), or strings.
  std::vector<double> numbers;
  std::vector<std::string> strings;
  std::vector<std::string> scales;  // per dimension: the path of the attached dimension scale
};

// (object path, attribute name): datasets, groups and links have an empty attribute name, so that
// each object's attributes sort right after it.
using ItemKey = std::pair<std::string, std::string>;
using FileItems = std::map<ItemKey, StoredItem>;

// `/plant/cure` for a dataset, OBJECT@NAME (`/metrics@energy`) for an attribute.
inline std::string ItemPath(const ItemKey& key) {
  return key.second.empty() ? key.first : key.first + "@" + key.second;
}

// A row-major run of elements of a dataset: `first` and `size` in the flattened order, and the
// same as an HDF5 hyperslab (`start`, `count` per dimension).
struct Block {
  std::uint64_t first = 0;
  std::uint64_t size = 0;
  std::vector<std::uint64_t> start, count;
};

// The blocks of a dataset of `shape`, in order, each at most about `max_values` elements (up to 4
// times that to cover whole chunks, so that no chunk is decompressed twice), at least one
// element. A scalar is one block; an empty dataset has none.
std::vector<Block> SplitIntoBlocks(const std::vector<std::uint64_t>& shape,
                                   const std::vector<std::uint64_t>& chunk,
                                   std::uint64_t max_values);

// An open run file. Hold common::hdf5::Hdf5Mutex() (common/hdf5_support.hpp) for its whole life: it
// keeps HDF5 objects open between calls. Every HDF5 object it opens is closed when a call returns
// or throws, and the file when it is destroyed.
class RunFileReader {
 public:
  // Opens `path` and reads its items. Throws common::InputError naming the file when it is
  // missing, unreadable or not HDF5.
  explicit RunFileReader(const std::string& path);
  ~RunFileReader();
  RunFileReader(const RunFileReader&) = delete;
  RunFileReader& operator=(const RunFileReader&) = delete;

  const FileItems& items() const;

  // The elements `block` of the dataset at `path`, as doubles (numeric) or strings. Throws
  // common::InputError naming the file and the dataset when the read fails.
  void ReadBlock(const std::string& path, const Block& block, std::vector<double>& out) const;
  void ReadBlock(const std::string& path, const Block& block, std::vector<std::string>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace curesim::io::internal
