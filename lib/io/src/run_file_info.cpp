// Reading back the status, resolved scenario and metrics of a run file (run_file_info.hpp). Calls
// HDF5 under common::hdf5::Hdf5Mutex() like the writer and the comparison; errors are not printed.
#include "curesim/io/run_file_info.hpp"

#include <hdf5.h>

#include <filesystem>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "curesim/common/hdf5_support.hpp"

namespace curesim::io {
namespace {

// Owns one identifier (invalid ones included) and closes it with the matching H5?close.
class Id {
 public:
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() {
    if (id_ >= 0) close_(id_);
  }
  bool valid() const { return id_ >= 0; }
  hid_t get() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// A scalar string read as a variable-length UTF-8 string (how the writer stores every string).
std::optional<std::string> ReadString(hid_t object, bool is_attribute) {
  const Id type(is_attribute ? H5Aget_type(object) : H5Dget_type(object), H5Tclose);
  if (!type.valid() || H5Tget_class(type.get()) != H5T_STRING ||
      H5Tis_variable_str(type.get()) <= 0) {
    return std::nullopt;
  }
  const Id memory(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!memory.valid() || H5Tset_size(memory.get(), H5T_VARIABLE) < 0 ||
      H5Tset_cset(memory.get(), H5T_CSET_UTF8) < 0) {
    return std::nullopt;
  }
  const Id space(is_attribute ? H5Aget_space(object) : H5Dget_space(object), H5Sclose);
  if (!space.valid() || H5Sget_simple_extent_type(space.get()) != H5S_SCALAR) return std::nullopt;
  char* data = nullptr;
  const herr_t read = is_attribute
                          ? H5Aread(object, memory.get(), &data)
                          : H5Dread(object, memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &data);
  if (read < 0) return std::nullopt;
  std::string out = data != nullptr ? data : "";
  H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, &data);
  return out;
}

}  // namespace

std::optional<RunFileInfo> ReadRunFileInfo(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return std::nullopt;

  const std::lock_guard<std::mutex> lock(common::hdf5::Hdf5Mutex());
  const common::hdf5::QuietHdf5Errors quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) return std::nullopt;
  const Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) return std::nullopt;

  RunFileInfo info;
  {
    const Id status(H5Aopen_by_name(file.get(), "/", "status", H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!status.valid()) return std::nullopt;
    auto text = ReadString(status.get(), true);
    if (!text) return std::nullopt;
    info.status = std::move(*text);
  }
  {
    if (H5Lexists(file.get(), "/input", H5P_DEFAULT) <= 0 ||
        H5Lexists(file.get(), "/input/scenario", H5P_DEFAULT) <= 0) {
      return std::nullopt;
    }
    const Id scenario(H5Dopen2(file.get(), "/input/scenario", H5P_DEFAULT), H5Dclose);
    if (!scenario.valid()) return std::nullopt;
    auto text = ReadString(scenario.get(), false);
    if (!text) return std::nullopt;
    info.scenario_yaml = std::move(*text);
  }
  if (H5Lexists(file.get(), "/metrics", H5P_DEFAULT) > 0) {
    const Id metrics(H5Oopen(file.get(), "/metrics", H5P_DEFAULT), H5Oclose);
    if (!metrics.valid()) return std::nullopt;
    std::vector<std::string> names;
    hsize_t index = 0;
    const herr_t listed = H5Aiterate2(
        metrics.get(), H5_INDEX_NAME, H5_ITER_INC, &index,
        [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
          static_cast<std::vector<std::string>*>(data)->push_back(name);
          return 0;
        },
        &names);
    if (listed < 0) return std::nullopt;
    for (const std::string& name : names) {
      const Id attribute(H5Aopen(metrics.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
      if (!attribute.valid()) return std::nullopt;
      const Id type(H5Aget_type(attribute.get()), H5Tclose);
      if (!type.valid() || H5Tget_class(type.get()) != H5T_FLOAT) continue;
      double value = 0.0;
      if (H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value) < 0) return std::nullopt;
      info.metrics[name] = value;
    }
  }
  return info;
}

}  // namespace curesim::io
