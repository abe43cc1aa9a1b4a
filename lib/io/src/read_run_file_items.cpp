// Reading a run file whole into memory for the comparison (run_file_items.hpp), under the
// process-wide HDF5 lock shared with the writer (hdf5_lock.hpp).
//
// HDF5 iteration callbacks are C: they only collect names and never throw; the work (and every
// exception) happens after the iteration returns.

#include <hdf5.h>
#include <hdf5_hl.h>

#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

#include "curesim/common/errors.hpp"
#include "hdf5_lock.hpp"
#include "hdf5_support.hpp"
#include "run_file_items.hpp"

namespace curesim::io::internal {
namespace {

std::pair<ValueKind, std::string> DescribeType(hid_t type) {
  const std::size_t bits = 8 * H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_FLOAT:
      return {ValueKind::kNumeric, "float" + std::to_string(bits)};
    case H5T_INTEGER:
      return {ValueKind::kNumeric,
              (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits)};
    case H5T_STRING:
      return {ValueKind::kString, H5Tis_variable_str(type) > 0
                                      ? std::string("string")
                                      : "fixed-string(" + std::to_string(bits / 8) + ")"};
    case H5T_COMPOUND:
      return {ValueKind::kOther, "compound"};
    case H5T_REFERENCE:
      return {ValueKind::kOther, "reference"};
    case H5T_VLEN:
      return {ValueKind::kOther, "vlen"};
    case H5T_ENUM:
      return {ValueKind::kOther, "enum"};
    case H5T_ARRAY:
      return {ValueKind::kOther, "array"};
    case H5T_OPAQUE:
      return {ValueKind::kOther, "opaque"};
    case H5T_BITFIELD:
      return {ValueKind::kOther, "bitfield"};
    default:
      return {ValueKind::kOther, "unknown"};
  }
}

std::pair<std::vector<std::uint64_t>, std::uint64_t> ShapeOf(hid_t space, const std::string& what) {
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) internal::ThrowHdf5Failure("reading the rank of " + what);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) Check(H5Sget_simple_extent_dims(space, dims.data(), nullptr), "shape of " + what);
  const hssize_t points = H5Sget_simple_extent_npoints(space);
  if (points < 0) internal::ThrowHdf5Failure("size of " + what);
  return {std::vector<std::uint64_t>(dims.begin(), dims.end()), static_cast<std::uint64_t>(points)};
}

// Reads the values of a dataset or an attribute through `read(memory_type, buffer)`.
template <class Read>
void ReadValues(StoredItem& item, hid_t file_type, hid_t space, std::uint64_t count,
                const std::string& what, Read read) {
  if (count == 0 || item.kind == ValueKind::kOther) return;
  if (item.kind == ValueKind::kNumeric) {
    item.numbers.resize(count);
    Check(read(H5T_NATIVE_DOUBLE, item.numbers.data()), "reading " + what);
    return;
  }
  if (H5Tis_variable_str(file_type) > 0) {
    std::vector<char*> pointers(count, nullptr);
    Check(read(file_type, pointers.data()), "reading " + what);
    for (const char* p : pointers) item.strings.emplace_back(p ? p : "");
#if H5_VERSION_GE(1, 12, 0)
    H5Treclaim(file_type, space, H5P_DEFAULT, pointers.data());
#else
    H5Dvlen_reclaim(file_type, space, H5P_DEFAULT, pointers.data());
#endif
    return;
  }
  const std::size_t size = H5Tget_size(file_type);
  std::vector<char> bytes(count * size);
  Check(read(file_type, bytes.data()), "reading " + what);
  const bool space_padded = H5Tget_strpad(file_type) == H5T_STR_SPACEPAD;
  for (std::uint64_t i = 0; i < count; ++i) {
    std::string text(bytes.data() + i * size, size);
    if (const auto nul = text.find('\0'); nul != std::string::npos) text.resize(nul);
    if (space_padded) text.erase(text.find_last_not_of(' ') + 1);
    item.strings.push_back(std::move(text));
  }
}

std::vector<std::string> AttributeNames(hid_t object, const std::string& what) {
  std::vector<std::string> names;
  hsize_t index = 0;
  Check(H5Aiterate2(
            object, H5_INDEX_NAME, H5_ITER_INC, &index,
            [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
              try {
                static_cast<std::vector<std::string>*>(data)->push_back(name);
                return 0;
              } catch (...) {
                return -1;
              }
            },
            &names),
        "listing the attributes of " + what);
  return names;
}

void ReadAttributes(hid_t object, const std::string& object_path, FileItems& items) {
  for (const std::string& name : AttributeNames(object, object_path)) {
    const std::string what = "attribute " + object_path + "@" + name;
    const Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose, "opening " + what);
    const Handle type(H5Aget_type(attribute.get()), H5Tclose, "reading the type of " + what);
    const auto [kind, type_name] = DescribeType(type.get());
    if (kind == ValueKind::kOther) continue;  // dimension-scale bookkeeping: object references
    const Handle space(H5Aget_space(attribute.get()), H5Sclose, "reading the shape of " + what);
    StoredItem item;
    item.kind = kind;
    item.type_name = type_name;
    std::uint64_t count = 0;
    std::tie(item.shape, count) = ShapeOf(space.get(), what);
    ReadValues(item, type.get(), space.get(), count, what, [&](hid_t memory_type, void* buffer) {
      return H5Aread(attribute.get(), memory_type, buffer);
    });
    items[{object_path, name}] = std::move(item);
  }
}

// The path of the first dimension scale attached to each dimension ("" if none).
std::vector<std::string> AttachedScales(hid_t dataset, std::size_t rank) {
  std::vector<std::string> scales(rank);
  if (H5DSis_scale(dataset) > 0) {
    // A scale is its own coordinate: /time's value at k is the time at k.
    char name[512] = {};
    if (rank == 1 && H5Iget_name(dataset, name, sizeof name) > 0) scales[0] = name;
    return scales;
  }
  for (unsigned d = 0; d < rank; ++d) {
    if (H5DSget_num_scales(dataset, d) <= 0) continue;
    std::string path;
    H5DSiterate_scales(
        dataset, d, nullptr,
        [](hid_t, unsigned, hid_t scale, void* data) -> herr_t {
          char name[512] = {};
          if (H5Iget_name(scale, name, sizeof name) <= 0) return 0;
          try {
            *static_cast<std::string*>(data) = name;
          } catch (...) {
            return -1;
          }
          return 1;  // the first one is enough
        },
        &path);
    H5Eclear2(H5E_DEFAULT);
    scales[d] = path;
  }
  return scales;
}

void ReadDataset(hid_t file, const std::string& path, FileItems& items) {
  const std::string what = "dataset " + path;
  const Handle dataset(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose, "opening " + what);
  const Handle type(H5Dget_type(dataset.get()), H5Tclose, "reading the type of " + what);
  const Handle space(H5Dget_space(dataset.get()), H5Sclose, "reading the shape of " + what);
  StoredItem item;
  std::tie(item.kind, item.type_name) = DescribeType(type.get());
  std::uint64_t count = 0;
  std::tie(item.shape, count) = ShapeOf(space.get(), what);
  ReadValues(item, type.get(), space.get(), count, what, [&](hid_t memory_type, void* buffer) {
    return H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  });
  item.scales = AttachedScales(dataset.get(), item.shape.size());
  items[{path, ""}] = std::move(item);
  ReadAttributes(dataset.get(), path, items);
}

// Absolute paths of every group and dataset below the root, in name order.
std::vector<std::pair<std::string, H5I_type_t>> ListObjects(hid_t file) {
  std::vector<std::pair<std::string, H5I_type_t>> objects;
  Check(H5Lvisit(
            file, H5_INDEX_NAME, H5_ITER_INC,
            [](hid_t group, const char* name, const H5L_info_t* info, void* data) -> herr_t {
              if (info->type != H5L_TYPE_HARD) return 0;  // soft and external links: not followed
              const hid_t object = H5Oopen(group, name, H5P_DEFAULT);
              if (object < 0) return -1;
              const H5I_type_t type = H5Iget_type(object);
              H5Oclose(object);
              try {
                static_cast<std::vector<std::pair<std::string, H5I_type_t>>*>(data)->emplace_back(
                    std::string("/").append(name), type);
                return 0;
              } catch (...) {
                return -1;
              }
            },
            &objects),
        "listing the objects of the file");
  return objects;
}

}  // namespace

FileItems ReadRunFileItems(const std::string& path) {
  const auto input_error = [&](const std::string& message) {
    return common::InputError({{path, 0, 0, "", message}});
  };
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw input_error("no such file");
  if (std::filesystem::is_directory(path, error)) throw input_error("is a directory, not a file");

  const std::lock_guard<std::mutex> lock(internal::Hdf5Mutex());
  const QuietHdf5Errors quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw input_error("not an HDF5 file");
  }
  try {
    FileItems items;
    const Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "opening");
    {
      const Handle root(H5Gopen2(file.get(), "/", H5P_DEFAULT), H5Gclose, "opening /");
      ReadAttributes(root.get(), "/", items);
    }
    for (const auto& [object_path, type] : ListObjects(file.get())) {
      if (type == H5I_DATASET) {
        ReadDataset(file.get(), object_path, items);
      } else if (type == H5I_GROUP) {
        const Handle group(H5Gopen2(file.get(), object_path.c_str(), H5P_DEFAULT), H5Gclose,
                           "opening group " + object_path);
        ReadAttributes(group.get(), object_path, items);
      }
    }
    return items;
  } catch (const Hdf5Failure& e) {
    throw input_error(std::string("cannot read: ") + e.what());
  }
}

}  // namespace curesim::io::internal
