// Reading a run file for the comparison (run_file_items.hpp): the structure and the attributes
// at once, the datasets' values block by block, under the process-wide HDF5 lock shared with the
// writer (common/hdf5_support.hpp).
//
// HDF5 iteration callbacks are C: they only collect names and never throw; the work (and every
// exception) happens after the iteration returns. Every identifier is owned by a Handle, so no
// path leaves one open. The dimension scales are found by reading DIMENSION_LIST's references
// by name (H5Rget_name), not through H5DSiterate_scales, which opens each referenced object and
// on a dangling reference fails with identifiers left open.

#include <hdf5.h>
#include <hdf5_hl.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <tuple>
#include <utility>
#include <vector>

#include "curesim/common/errors.hpp"
#include "curesim/common/hdf5_support.hpp"
#include "run_file_items.hpp"

namespace curesim::io::internal {

using common::hdf5::Check;
using common::hdf5::Handle;
using common::hdf5::Hdf5Failure;
using common::hdf5::QuietHdf5Errors;
using common::hdf5::ThrowHdf5Failure;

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
  if (rank < 0) ThrowHdf5Failure("reading the rank of " + what);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) Check(H5Sget_simple_extent_dims(space, dims.data(), nullptr), "shape of " + what);
  const hssize_t points = H5Sget_simple_extent_npoints(space);
  if (points < 0) ThrowHdf5Failure("size of " + what);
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
    item.object = ObjectKind::kAttribute;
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

// The chunk extents of a chunked dataset; empty for contiguous or compact storage.
std::vector<std::uint64_t> ChunkOf(hid_t dataset, std::size_t rank, const std::string& what) {
  const Handle dcpl(H5Dget_create_plist(dataset), H5Pclose, "reading the properties of " + what);
  if (rank == 0 || H5Pget_layout(dcpl.get()) != H5D_CHUNKED) return {};
  std::vector<hsize_t> chunk(rank);
  if (H5Pget_chunk(dcpl.get(), static_cast<int>(rank), chunk.data()) != static_cast<int>(rank)) {
    ThrowHdf5Failure("reading the chunks of " + what);
  }
  return {chunk.begin(), chunk.end()};
}

// The name an object reference points at; "" when it dangles (its object was deleted).
std::string ReferencedName(hid_t object, const hobj_ref_t& reference) {
  char name[512] = {};
  const ssize_t length = H5Rget_name(object, H5R_OBJECT, &reference, name, sizeof name);
  H5Eclear2(H5E_DEFAULT);
  return length > 0 ? std::string(name) : std::string();
}

// The path of the first dimension scale attached to each dimension ("" if none or dangling),
// from the dataset's DIMENSION_LIST attribute (one variable-length list of object references per
// dimension, as H5DSattach_scale writes it).
std::vector<std::string> AttachedScales(hid_t dataset, std::size_t rank, const std::string& what) {
  std::vector<std::string> scales(rank);
  if (H5DSis_scale(dataset) > 0) {
    // A scale is its own coordinate: /time's value at k is the time at k.
    char name[512] = {};
    if (rank == 1 && H5Iget_name(dataset, name, sizeof name) > 0) scales[0] = name;
    H5Eclear2(H5E_DEFAULT);
    return scales;
  }
  H5Eclear2(H5E_DEFAULT);
  if (rank == 0 || H5Aexists(dataset, "DIMENSION_LIST") <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return scales;
  }
  const std::string list = "attribute DIMENSION_LIST of " + what;
  const Handle attribute(H5Aopen(dataset, "DIMENSION_LIST", H5P_DEFAULT), H5Aclose,
                         "opening " + list);
  const Handle space(H5Aget_space(attribute.get()), H5Sclose, "reading the shape of " + list);
  if (H5Sget_simple_extent_npoints(space.get()) != static_cast<hssize_t>(rank)) return scales;
  const Handle type(H5Aget_type(attribute.get()), H5Tclose, "reading the type of " + list);
  if (H5Tget_class(type.get()) != H5T_VLEN) return scales;
  const Handle memory_type(H5Tvlen_create(H5T_STD_REF_OBJ), H5Tclose, "a reference list type");
  std::vector<hvl_t> lists(rank, hvl_t{0, nullptr});
  if (H5Aread(attribute.get(), memory_type.get(), lists.data()) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return scales;  // bookkeeping that cannot be read only costs the coordinates of a report
  }
  for (std::size_t d = 0; d < rank; ++d) {
    if (lists[d].len > 0 && lists[d].p != nullptr) {
      scales[d] = ReferencedName(dataset, static_cast<const hobj_ref_t*>(lists[d].p)[0]);
    }
  }
  H5Dvlen_reclaim(memory_type.get(), space.get(), H5P_DEFAULT, lists.data());
  return scales;
}

void ReadDataset(hid_t file, const std::string& path, FileItems& items) {
  const std::string what = "dataset " + path;
  const Handle dataset(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose, "opening " + what);
  const Handle type(H5Dget_type(dataset.get()), H5Tclose, "reading the type of " + what);
  const Handle space(H5Dget_space(dataset.get()), H5Sclose, "reading the shape of " + what);
  StoredItem item;
  std::tie(item.kind, item.type_name) = DescribeType(type.get());
  std::tie(item.shape, std::ignore) = ShapeOf(space.get(), what);
  item.chunk = ChunkOf(dataset.get(), item.shape.size(), what);
  item.scales = AttachedScales(dataset.get(), item.shape.size(), what);
  items[{path, ""}] = std::move(item);
  ReadAttributes(dataset.get(), path, items);
}

// "soft link to /x", "external link to FILE:/x": what a link that is not a hard link points at.
std::string DescribeLink(hid_t file, const std::string& path) {
  H5L_info_t info{};
  Check(H5Lget_info(file, path.c_str(), &info, H5P_DEFAULT), "reading link " + path);
  if (info.type != H5L_TYPE_SOFT && info.type != H5L_TYPE_EXTERNAL) return "user-defined link";
  std::vector<char> value(info.u.val_size + 1, '\0');
  Check(H5Lget_val(file, path.c_str(), value.data(), info.u.val_size, H5P_DEFAULT),
        "reading link " + path);
  if (info.type == H5L_TYPE_SOFT) return "soft link to " + std::string(value.data());
  unsigned flags = 0;
  const char* target_file = nullptr;
  const char* target_object = nullptr;
  Check(H5Lunpack_elink_val(value.data(), info.u.val_size, &flags, &target_file, &target_object),
        "reading external link " + path);
  return "external link to " + std::string(target_file ? target_file : "?") + ":" +
         (target_object ? target_object : "?");
}

// Absolute paths of every group, dataset and link (H5I_BADID: not a hard link) below the root, in
// name order.
std::vector<std::pair<std::string, H5I_type_t>> ListObjects(hid_t file) {
  std::vector<std::pair<std::string, H5I_type_t>> objects;
  Check(H5Lvisit(
            file, H5_INDEX_NAME, H5_ITER_INC,
            [](hid_t group, const char* name, const H5L_info_t* info, void* data) -> herr_t {
              // Soft and external links are listed, not followed: H5I_BADID marks them.
              H5I_type_t type = H5I_BADID;
              if (info->type == H5L_TYPE_HARD) {
                const hid_t object = H5Oopen(group, name, H5P_DEFAULT);
                if (object < 0) return -1;
                type = H5Iget_type(object);
                H5Oclose(object);
              }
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

std::vector<Block> SplitIntoBlocks(const std::vector<std::uint64_t>& shape,
                                   const std::vector<std::uint64_t>& chunk,
                                   std::uint64_t max_values) {
  const std::size_t rank = shape.size();
  if (rank == 0) return {Block{0, 1, {}, {}}};
  std::uint64_t total = 1;
  for (const std::uint64_t extent : shape) total *= extent;
  if (total == 0) return {};
  max_values = std::max<std::uint64_t>(1, max_values);
  // The first dimension `split` whose trailing dimensions fit in a block: a block is whole
  // trailing slices, `step` of them along `split`, at one index of every dimension before it.
  std::size_t split = 0;
  std::uint64_t inner = total / shape[0];
  while (inner > max_values) inner /= shape[++split];
  std::uint64_t step = std::max<std::uint64_t>(1, max_values / inner);
  const std::uint64_t chunk_extent = split < chunk.size() ? chunk[split] : 0;
  if (chunk_extent > 0) {
    if (step >= chunk_extent) {
      step -= step % chunk_extent;
    } else if (chunk_extent * inner <= 4 * max_values) {
      step = chunk_extent;
    }
  }
  std::uint64_t outer = 1;
  for (std::size_t d = 0; d < split; ++d) outer *= shape[d];
  std::vector<Block> blocks;
  for (std::uint64_t o = 0; o < outer; ++o) {
    Block block;
    block.start.assign(rank, 0);
    block.count = shape;
    for (std::size_t d = split, rest = o; d-- > 0; rest /= shape[d]) {
      block.start[d] = rest % shape[d];
      block.count[d] = 1;
    }
    for (std::uint64_t j = 0; j < shape[split]; j += step) {
      block.start[split] = j;
      block.count[split] = std::min(step, shape[split] - j);
      block.first = (o * shape[split] + j) * inner;
      block.size = block.count[split] * inner;
      blocks.push_back(block);
    }
  }
  return blocks;
}

struct RunFileReader::Impl {
  std::string path;
  QuietHdf5Errors quiet;  // for the reader's life, restored before the caller's next HDF5 call
  std::optional<Handle> file;
  FileItems items;
  // The dataset of the last ReadBlock, kept open so that its chunk cache serves the next block.
  mutable std::string open_path;
  mutable std::optional<Handle> open_dataset;

  common::InputError Error(const std::string& message) const {
    return common::InputError({{path, 0, 0, "", message}});
  }

  hid_t Dataset(const std::string& dataset_path) const {
    if (!open_dataset || open_path != dataset_path) {
      open_dataset.reset();
      open_dataset.emplace(H5Dopen2(file->get(), dataset_path.c_str(), H5P_DEFAULT), H5Dclose,
                           "opening dataset " + dataset_path);
      open_path = dataset_path;
    }
    return open_dataset->get();
  }

  // Reads `block` of the dataset through `read(dataset, memory_space, file_space)`.
  template <class Read>
  void ReadSelection(const std::string& dataset_path, const Block& block, Read read) const {
    try {
      const hid_t dataset = Dataset(dataset_path);
      const Handle file_space(H5Dget_space(dataset), H5Sclose,
                              "reading the shape of " + dataset_path);
      const hsize_t size = block.size;
      const Handle memory_space(H5Screate_simple(1, &size, nullptr), H5Sclose,
                                "a block's dataspace");
      if (!block.start.empty()) {
        const std::vector<hsize_t> start(block.start.begin(), block.start.end());
        const std::vector<hsize_t> count(block.count.begin(), block.count.end());
        Check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr,
                                  count.data(), nullptr),
              "selecting a block of " + dataset_path);
      }
      read(dataset, memory_space.get(), file_space.get());
    } catch (const Hdf5Failure& e) {
      open_dataset.reset();
      throw Error(std::string("cannot read: ") + e.what());
    }
  }
};

RunFileReader::RunFileReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  Impl& impl = *impl_;
  impl.path = path;
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw impl.Error("no such file");
  if (std::filesystem::is_directory(path, error)) throw impl.Error("is a directory, not a file");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw impl.Error("not an HDF5 file");
  }
  try {
    // Strong close: whatever is still open when the file closes is closed with it, so no object
    // outlives the file and the library's shutdown has nothing left to flush or free.
    const Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "creating file-access properties");
    Check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "setting the file close degree");
    impl.file.emplace(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose, "opening");
    const hid_t file = impl.file->get();
    {
      const Handle root(H5Gopen2(file, "/", H5P_DEFAULT), H5Gclose, "opening /");
      ReadAttributes(root.get(), "/", impl.items);
    }
    for (const auto& [object_path, type] : ListObjects(file)) {
      if (type == H5I_DATASET) {
        ReadDataset(file, object_path, impl.items);
      } else if (type == H5I_GROUP) {
        const Handle group(H5Gopen2(file, object_path.c_str(), H5P_DEFAULT), H5Gclose,
                           "opening group " + object_path);
        StoredItem item;
        item.object = ObjectKind::kGroup;
        item.type_name = "group";
        impl.items[{object_path, ""}] = std::move(item);
        ReadAttributes(group.get(), object_path, impl.items);
      } else if (type == H5I_BADID) {
        StoredItem item;
        item.object = ObjectKind::kLink;
        item.type_name = DescribeLink(file, object_path);
        impl.items[{object_path, ""}] = std::move(item);
      }
    }
  } catch (const Hdf5Failure& e) {
    throw impl.Error(std::string("cannot read: ") + e.what());
  }
}

RunFileReader::~RunFileReader() = default;

const FileItems& RunFileReader::items() const { return impl_->items; }

void RunFileReader::ReadBlock(const std::string& path, const Block& block,
                              std::vector<double>& out) const {
  out.resize(block.size);
  impl_->ReadSelection(path, block, [&](hid_t dataset, hid_t memory_space, hid_t file_space) {
    Check(H5Dread(dataset, H5T_NATIVE_DOUBLE, memory_space, file_space, H5P_DEFAULT, out.data()),
          "reading dataset " + path);
  });
}

void RunFileReader::ReadBlock(const std::string& path, const Block& block,
                              std::vector<std::string>& out) const {
  out.clear();
  impl_->ReadSelection(path, block, [&](hid_t dataset, hid_t memory_space, hid_t file_space) {
    const Handle type(H5Dget_type(dataset), H5Tclose, "reading the type of " + path);
    StoredItem item;
    item.kind = ValueKind::kString;
    ReadValues(item, type.get(), memory_space, block.size, "dataset " + path,
               [&](hid_t memory_type, void* buffer) {
                 return H5Dread(dataset, memory_type, memory_space, file_space, H5P_DEFAULT,
                                buffer);
               });
    out = std::move(item.strings);
  });
}

}  // namespace curesim::io::internal
