#pragma once
// Header-only read-back helper for tests of HDF5 output, on the HDF5 C API: datasets as doubles
// with their shape, string/double/int64 attributes, the list of datasets and attributes, the
// stored (compressed) chunk bytes and object timestamps. Every failure throws std::runtime_error.
//
// The test targets do not get HDF5's include directory from CMake (curesim_core links HDF5
// PRIVATE), so the header is found through Debian's serial path when it is not on the path.

#if __has_include(<hdf5.h>)
#include <hdf5.h>
#include <hdf5_hl.h>
#elif __has_include(<hdf5/serial/hdf5.h>)
#include <hdf5/serial/hdf5.h>
#include <hdf5/serial/hdf5_hl.h>
#else
#error "hdf5.h not found: add ${HDF5_INCLUDE_DIRS} to the test target's include directories"
#endif

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace curesim::support {

// Owns one identifier; closes it with the matching H5?close.
class H5Id {
 public:
  H5Id(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw std::runtime_error("HDF5 reader: " + what + " failed");
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  H5Id(H5Id&& other) noexcept : id_(std::exchange(other.id_, -1)), close_(other.close_) {}
  H5Id& operator=(H5Id&&) = delete;
  ~H5Id() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

inline void H5Check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5 reader: " + what + " failed");
}

struct DatasetValues {
  std::vector<hsize_t> shape;  // empty for a scalar
  std::vector<double> values;  // row-major, converted to double by HDF5
};

// A file opened read-only, with HDF5's error printing off while it is open.
class H5Reader {
 public:
  explicit H5Reader(const std::string& path)
      : quiet_(Quiet()),
        file_(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "opening " + path) {}
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;
  ~H5Reader() { H5Eset_auto2(H5E_DEFAULT, quiet_.first, quiet_.second); }

  hid_t file() const { return file_.get(); }

  H5Id OpenDataset(const std::string& path) const {
    return H5Id(H5Dopen2(file_.get(), path.c_str(), H5P_DEFAULT), H5Dclose, "opening " + path);
  }

  H5Id OpenObject(const std::string& path) const {
    return H5Id(H5Oopen(file_.get(), path.c_str(), H5P_DEFAULT), H5Oclose, "opening " + path);
  }

  bool Exists(const std::string& path) const {
    return H5Lexists(file_.get(), path.c_str(), H5P_DEFAULT) > 0;
  }

  DatasetValues ReadDoubles(const std::string& path) const {
    const H5Id dataset = OpenDataset(path);
    DatasetValues out;
    out.shape = Shape(dataset.get(), path);
    hsize_t count = 1;
    for (hsize_t d : out.shape) count *= d;
    out.values.resize(count);
    if (count > 0) {
      H5Check(H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                      out.values.data()),
              "reading " + path);
    }
    return out;
  }

  // File type of a dataset: class (H5T_FLOAT, H5T_INTEGER, H5T_STRING), size in bytes, sign.
  struct TypeInfo {
    H5T_class_t type_class;
    std::size_t size;
    H5T_sign_t sign;
  };
  TypeInfo DatasetType(const std::string& path) const {
    const H5Id dataset = OpenDataset(path);
    const H5Id type(H5Dget_type(dataset.get()), H5Tclose, "type of " + path);
    const H5T_class_t type_class = H5Tget_class(type.get());
    return {type_class, H5Tget_size(type.get()),
            type_class == H5T_INTEGER ? H5Tget_sign(type.get()) : H5T_SGN_ERROR};
  }

  std::string ReadStringDataset(const std::string& path) const {
    const H5Id dataset = OpenDataset(path);
    const H5Id type(H5Dget_type(dataset.get()), H5Tclose, "type of " + path);
    RequireVariableUtf8(type.get(), path);
    const H5Id space(H5Dget_space(dataset.get()), H5Sclose, "dataspace of " + path);
    char* data = nullptr;
    H5Check(H5Dread(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &data),
            "reading " + path);
    std::string out = data ? data : "";
    H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, &data);
    return out;
  }

  // A scalar variable-length UTF-8 string attribute (throws if it is anything else).
  std::string ReadStringAttribute(const std::string& object, const std::string& name) const {
    const H5Id attribute = OpenAttribute(object, name);
    const std::string what = "attribute " + name + " of " + object;
    const H5Id type(H5Aget_type(attribute.get()), H5Tclose, "type of " + what);
    RequireVariableUtf8(type.get(), what);
    const H5Id space(H5Aget_space(attribute.get()), H5Sclose, "dataspace of " + what);
    if (H5Sget_simple_extent_type(space.get()) != H5S_SCALAR) {
      throw std::runtime_error(what + " is not scalar");
    }
    char* data = nullptr;
    H5Check(H5Aread(attribute.get(), type.get(), &data), "reading " + what);
    std::string out = data ? data : "";
    H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, &data);
    return out;
  }

  double ReadDoubleAttribute(const std::string& object, const std::string& name) const {
    const H5Id attribute = OpenAttribute(object, name);
    double value = 0.0;
    H5Check(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value), "reading attribute " + name);
    return value;
  }

  std::int64_t ReadInt64Attribute(const std::string& object, const std::string& name) const {
    const H5Id attribute = OpenAttribute(object, name);
    const H5Id type(H5Aget_type(attribute.get()), H5Tclose, "type of attribute " + name);
    if (H5Tget_class(type.get()) != H5T_INTEGER || H5Tget_size(type.get()) != 8) {
      throw std::runtime_error("attribute " + name + " of " + object + " is not a 64-bit integer");
    }
    std::int64_t value = 0;
    H5Check(H5Aread(attribute.get(), H5T_NATIVE_INT64, &value), "reading attribute " + name);
    return value;
  }

  std::vector<std::string> AttributeNames(const std::string& object) const {
    const H5Id id = OpenObject(object);
    std::vector<std::string> names;
    hsize_t index = 0;
    H5Check(H5Aiterate2(
                id.get(), H5_INDEX_NAME, H5_ITER_INC, &index,
                [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
                  static_cast<std::vector<std::string>*>(data)->push_back(name);
                  return 0;
                },
                &names),
            "listing attributes of " + object);
    return names;
  }

  // Absolute paths of every dataset in the file, in name order.
  std::vector<std::string> ListDatasets() const {
    struct Visit {
      hid_t file;
      std::vector<std::string> paths;
    } visit{file_.get(), {}};
    H5Check(H5Lvisit(
                file_.get(), H5_INDEX_NAME, H5_ITER_INC,
                [](hid_t group, const char* name, const H5L_info_t*, void* data) -> herr_t {
                  auto& v = *static_cast<Visit*>(data);
                  const hid_t object = H5Oopen(group, name, H5P_DEFAULT);
                  if (object < 0) return -1;
                  if (H5Iget_type(object) == H5I_DATASET)
                    v.paths.push_back(std::string("/").append(name));
                  H5Oclose(object);
                  return 0;
                },
                &visit),
            "listing datasets");
    return visit.paths;
  }

  bool IsScale(const std::string& path) const {
    const H5Id dataset = OpenDataset(path);
    return H5DSis_scale(dataset.get()) > 0;
  }

  // The name given to H5DSset_scale.
  std::string ScaleName(const std::string& path) const {
    const H5Id dataset = OpenDataset(path);
    char name[256] = {};
    if (H5DSget_scale_name(dataset.get(), name, sizeof name) < 0) {
      throw std::runtime_error("no scale name on " + path);
    }
    return name;
  }

  bool IsAttached(const std::string& dataset_path, const std::string& scale_path,
                  unsigned dimension) const {
    const H5Id dataset = OpenDataset(dataset_path);
    const H5Id scale = OpenDataset(scale_path);
    const htri_t attached = H5DSis_attached(dataset.get(), scale.get(), dimension);
    H5Check(attached, "H5DSis_attached(" + dataset_path + ", " + scale_path + ")");
    return attached > 0;
  }

  int ScaleCount(const std::string& dataset_path, unsigned dimension) const {
    const H5Id dataset = OpenDataset(dataset_path);
    return H5DSget_num_scales(dataset.get(), dimension);
  }

  // Each stored chunk as it is on disk (after shuffle and deflate), in chunk index order.
  std::vector<std::vector<unsigned char>> StoredChunks(const std::string& path) const {
    const H5Id dataset = OpenDataset(path);
    const int rank = static_cast<int>(Shape(dataset.get(), path).size());
    // HDF5 1.10.8 rejects H5S_ALL here: pass the dataset's whole dataspace.
    const H5Id space(H5Dget_space(dataset.get()), H5Sclose, "dataspace of " + path);
    hsize_t chunk_count = 0;
    H5Check(H5Dget_num_chunks(dataset.get(), space.get(), &chunk_count), "chunk count of " + path);
    std::vector<std::vector<unsigned char>> chunks;
    for (hsize_t i = 0; i < chunk_count; ++i) {
      std::vector<hsize_t> offset(static_cast<std::size_t>(rank));
      unsigned filter_mask = 0;
      haddr_t address = 0;
      hsize_t size = 0;
      H5Check(H5Dget_chunk_info(dataset.get(), space.get(), i, offset.data(), &filter_mask,
                                &address, &size),
              "chunk info of " + path);
      std::vector<unsigned char> bytes(size);
      std::uint32_t filters = 0;
      H5Check(H5Dread_chunk(dataset.get(), H5P_DEFAULT, offset.data(), &filters, bytes.data()),
              "reading chunk of " + path);
      chunks.push_back(std::move(bytes));
    }
    return chunks;
  }

  // Chunk shape and filter ids of a dataset (empty chunk shape when not chunked).
  struct Storage {
    std::vector<hsize_t> chunk;
    std::vector<H5Z_filter_t> filters;
    std::vector<unsigned> deflate_level;  // client data of the deflate filter
  };
  Storage DatasetStorage(const std::string& path) const {
    const H5Id dataset = OpenDataset(path);
    const H5Id dcpl(H5Dget_create_plist(dataset.get()), H5Pclose, "dcpl of " + path);
    Storage out;
    if (H5Pget_layout(dcpl.get()) == H5D_CHUNKED) {
      out.chunk.resize(32);
      const int rank = H5Pget_chunk(dcpl.get(), 32, out.chunk.data());
      out.chunk.resize(static_cast<std::size_t>(rank));
    }
    const int filter_count = H5Pget_nfilters(dcpl.get());
    for (int i = 0; i < filter_count; ++i) {
      unsigned flags = 0;
      std::size_t values = 8;
      unsigned client[8] = {};
      char name[64] = {};
      unsigned config = 0;
      const H5Z_filter_t id = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &values,
                                             client, sizeof name, name, &config);
      out.filters.push_back(id);
      if (id == H5Z_FILTER_DEFLATE && values > 0) out.deflate_level.push_back(client[0]);
    }
    return out;
  }

  // Change time of an object's header (0 when timestamps are not tracked).
  std::int64_t ChangeTime(const std::string& path) const {
    H5O_info_t info{};
#if H5_VERSION_GE(1, 12, 0)
    H5Check(H5Oget_info_by_name3(file_.get(), path.c_str(), &info, H5O_INFO_TIME, H5P_DEFAULT),
            "object info of " + path);
#else
    H5Check(H5Oget_info_by_name2(file_.get(), path.c_str(), &info, H5O_INFO_TIME, H5P_DEFAULT),
            "object info of " + path);
#endif
    return static_cast<std::int64_t>(info.ctime);
  }

 private:
  static std::pair<H5E_auto2_t, void*> Quiet() {
    std::pair<H5E_auto2_t, void*> saved{nullptr, nullptr};
    H5Eget_auto2(H5E_DEFAULT, &saved.first, &saved.second);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return saved;
  }

  static std::vector<hsize_t> Shape(hid_t dataset, const std::string& path) {
    const H5Id space(H5Dget_space(dataset), H5Sclose, "dataspace of " + path);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) throw std::runtime_error("rank of " + path);
    std::vector<hsize_t> shape(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), shape.data(), nullptr);
    return shape;
  }

  static void RequireVariableUtf8(hid_t type, const std::string& what) {
    if (H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) <= 0 ||
        H5Tget_cset(type) != H5T_CSET_UTF8) {
      throw std::runtime_error(what + " is not a variable-length UTF-8 string");
    }
  }

  H5Id OpenAttribute(const std::string& object, const std::string& name) const {
    return H5Id(
        H5Aopen_by_name(file_.get(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose, "opening attribute " + name + " of " + object);
  }

  std::pair<H5E_auto2_t, void*> quiet_;
  H5Id file_;
};

}  // namespace curesim::support
