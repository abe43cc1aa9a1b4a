// The HDF5 output file of one run, written by walking the layout tables (run_file_layout.hpp):
// the groups, datasets and attributes of the content's output level.
// With read_run_file_items.cpp and run_file_info.cpp, a translation unit that includes hdf5.h;
// all hold common::hdf5::Hdf5Mutex() (common/hdf5_support.hpp) around their HDF5 calls. Every HDF5
// call is checked and turned into an exception naming the object; handles are RAII, so an exception
// closes everything. HDF5 builds the file in memory; its bytes are then written to a temporary
// file, synced and renamed, so every I/O error (a full disk) is a plain errno here, not a failure
// inside HDF5. Object timestamps are off and the file format is pinned (1.8 object formats), so
// equal content and provenance give byte-identical files.

#include "curesim/io/run_file.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <hdf5_hl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "curesim/common/hdf5_support.hpp"
#include "curesim/common/temporary_files.hpp"
#include "curesim/io/run_file_layout.hpp"

namespace curesim::io {
namespace {

static_assert(sizeof(int) == 4, "/controller/status and /iterations are written as int32");

using common::hdf5::Check;
using common::hdf5::Handle;
using common::hdf5::QuietHdf5Errors;
using common::hdf5::ThrowHdf5Failure;

// By default up to 16384 values (128 KiB of doubles) per chunk, at most 1024 cells wide, the rest
// along time: large enough for deflate to work, small enough that one frame or one cell's history
// touches few chunks and a chunk fits HDF5's default 1 MiB chunk cache.
constexpr hsize_t kChunkValues = 16384;
constexpr hsize_t kChunkMaxCells = 1024;
// The in-memory file grows in steps of 1 MiB at the full level (0.7-1.1 MB: one step, or two),
// 64 KiB below it: HDF5 zeroes each step as it allocates it, and a step of 1 MiB was mostly zeroed
// for nothing in a file of 9 KiB (metrics) or 42 KiB (final). (Steps of 64 KiB for a full file
// cost 10 % more page faults than one of 1 MiB: each growth moves the image.)
constexpr std::size_t kFullImageIncrement = std::size_t{1} << 20;
constexpr std::size_t kImageIncrement = std::size_t{64} << 10;
// HDF5's type-conversion buffer for a dataset write that converts (the variable-length strings):
// by default 1 MiB, allocated and zeroed at each such write, for a scalar of 16 bytes here.
constexpr std::size_t kConversionBufferBytes = 4096;

// The chunk's extent along a dimension of `extent` where at most `cap` fit: the extent cut into
// equal parts, so that the last chunk is not mostly padding (which HDF5 fills and compresses).
hsize_t BalancedChunk(hsize_t extent, hsize_t cap) {
  const hsize_t chunks = (extent + cap - 1) / cap;
  return (extent + chunks - 1) / chunks;
}

std::vector<hsize_t> ChunkDims(const std::vector<hsize_t>& dims, const StorageOptions& storage) {
  if (dims.size() == 2 && storage.chunk_rows > 0) {
    return {std::max<hsize_t>(1, std::min<hsize_t>(dims[0], storage.chunk_rows)), dims[1]};
  }
  std::vector<hsize_t> chunk(dims.size());
  hsize_t remaining = kChunkValues;
  for (std::size_t i = dims.size(); i-- > 0;) {
    const hsize_t cap = (i + 1 == dims.size() && dims.size() > 1) ? kChunkMaxCells : remaining;
    chunk[i] = BalancedChunk(dims[i], std::max<hsize_t>(1, std::min(cap, remaining)));
    remaining = std::max<hsize_t>(1, remaining / chunk[i]);
  }
  return chunk;
}

class RunFileWriter {
 public:
  RunFileWriter(const std::string& file_name, const StorageOptions& storage,
                std::size_t image_increment)
      : storage_(storage),
        string_type_(MakeStringType()),
        file_(CreateFile(file_name, image_increment)) {}

  Handle CreateGroup(const std::string& path) {
    Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "creating properties of group " + path);
    Check(H5Pset_obj_track_times(gcpl.get(), false), "switching off timestamps of group " + path);
    return Handle(H5Gcreate2(file_.get(), path.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                  H5Gclose, "creating group " + path);
  }

  // A numeric dataset with its `units`, written in one call from one contiguous buffer: chunked,
  // shuffled and deflated as the storage options say, or contiguous and unfiltered when it is
  // small or empty (K = 0: a chunk cannot have a zero extent).
  Handle WriteNumeric(const std::string& path, hid_t file_type, hid_t memory_type,
                      const void* values, const std::vector<hsize_t>& dims, const char* units) {
    Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
                 "creating dataspace of " + path);
    Handle dcpl = DatasetProperties(path);
    hsize_t count = 1;
    for (hsize_t d : dims) count *= d;
    const bool small = count * H5Tget_size(file_type) <= storage_.contiguous_max_bytes;
    if (count > 0 && !small) {
      const std::vector<hsize_t> chunk = ChunkDims(dims, storage_);
      Check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
            "setting chunks of " + path);
      if (storage_.deflate_level > 0) {
        if (storage_.shuffle)
          Check(H5Pset_shuffle(dcpl.get()), "setting shuffle filter of " + path);
        Check(H5Pset_deflate(dcpl.get(), storage_.deflate_level),
              "setting deflate filter of " + path);
      }
    }
    Handle dataset(H5Dcreate2(file_.get(), path.c_str(), file_type, space.get(), H5P_DEFAULT,
                              dcpl.get(), H5P_DEFAULT),
                   H5Dclose, "creating dataset " + path);
    if (count > 0) {
      Check(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values),
            "writing dataset " + path);
    }
    WriteString(dataset.get(), path, "units", units);
    return dataset;
  }

  Handle WriteDoubles(const std::string& path, const double* values,
                      const std::vector<hsize_t>& dims, const char* units) {
    return WriteNumeric(path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values, dims, units);
  }

  // Doubles stored as IEEE float32, each rounded to the nearest float.
  Handle WriteFloats(const std::string& path, std::span<const double> values,
                     const std::vector<hsize_t>& dims, const char* units) {
    const std::vector<float> rounded(values.begin(), values.end());
    return WriteNumeric(path, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, rounded.data(), dims, units);
  }

  Handle WriteInt32s(const std::string& path, const int* values, const std::vector<hsize_t>& dims,
                     const char* units) {
    return WriteNumeric(path, H5T_STD_I32LE, H5T_NATIVE_INT, values, dims, units);
  }

  // A scalar variable-length UTF-8 string dataset.
  void WriteStringDataset(const std::string& path, const std::string& text, const char* units) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose, "creating dataspace of " + path);
    Handle dcpl = DatasetProperties(path);
    Handle dataset(H5Dcreate2(file_.get(), path.c_str(), string_type_.get(), space.get(),
                              H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                   H5Dclose, "creating dataset " + path);
    Handle dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose, "creating transfer properties of " + path);
    Check(H5Pset_buffer(dxpl.get(), kConversionBufferBytes, nullptr, nullptr),
          "setting the conversion buffer of " + path);
    const char* data = text.c_str();
    Check(H5Dwrite(dataset.get(), string_type_.get(), H5S_ALL, H5S_ALL, dxpl.get(), &data),
          "writing dataset " + path);
    WriteString(dataset.get(), path, "units", units);
  }

  void WriteString(hid_t object, const std::string& object_path, const std::string& name,
                   const std::string& value) {
    const char* data = value.c_str();
    WriteAttribute(object, object_path, name, string_type_.get(), string_type_.get(), &data);
  }

  void WriteDouble(hid_t object, const std::string& object_path, const std::string& name,
                   double value) {
    WriteAttribute(object, object_path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
  }

  void WriteInt64(hid_t object, const std::string& object_path, const std::string& name,
                  std::int64_t value) {
    WriteAttribute(object, object_path, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
  }

  hid_t file() const { return file_.get(); }

  // The finished file's bytes, then the file closed. The file lives in memory only (the core
  // driver without a backing store), so neither this nor the close can meet an I/O error.
  std::vector<char> TakeImage(const std::string& file_name) {
    Check(H5Fflush(file_.get(), H5F_SCOPE_LOCAL), "flushing " + file_name);
    const ssize_t size = H5Fget_file_image(file_.get(), nullptr, 0);
    if (size < 0) ThrowHdf5Failure("measuring the image of " + file_name);
    std::vector<char> image(static_cast<std::size_t>(size));
    if (H5Fget_file_image(file_.get(), image.data(), image.size()) != size) {
      ThrowHdf5Failure("copying the image of " + file_name);
    }
    file_.Close("closing " + file_name);
    return image;
  }

 private:
  static Handle MakeStringType() {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "creating string type");
    Check(H5Tset_size(type.get(), H5T_VARIABLE), "making string type variable-length");
    Check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "making string type UTF-8");
    return type;
  }

  static Handle CreateFile(const std::string& file_name, std::size_t image_increment) {
    // The root group's timestamps are set through the file-creation list (a group-creation list).
    Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose, "creating file-creation properties");
    Check(H5Pset_obj_track_times(fcpl.get(), false), "switching off timestamps of /");
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "creating file-access properties");
    // Earliest possible object formats, never newer than 1.8's: readable by HDF5 >= 1.8 and
    // h5netcdf, and the bytes do not change when a newer library changes its default formats.
    Check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_EARLIEST, H5F_LIBVER_V18),
          "pinning the file format");
    // Closing the file fails if an object is still open: a leaked handle is an error, not a
    // silently half-closed file.
    Check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_SEMI), "setting the file close degree");
    // Built in memory and written out by WriteImage: a full disk or a failing mount is then an
    // error of write(2) with errno, never a failure inside HDF5's flush on close, after which
    // HDF5 1.10 keeps a half-closed file that crashes the library's shutdown at exit.
    Check(H5Pset_fapl_core(fapl.get(), image_increment, false), "choosing the in-memory driver");
    return Handle(H5Fcreate(file_name.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose,
                  "creating file " + file_name);
  }

  static Handle DatasetProperties(const std::string& path) {
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "creating properties of " + path);
    Check(H5Pset_obj_track_times(dcpl.get(), false), "switching off timestamps of " + path);
    return dcpl;
  }

  static void WriteAttribute(hid_t object, const std::string& object_path, const std::string& name,
                             hid_t file_type, hid_t memory_type, const void* value) {
    const std::string what = "attribute '" + name + "' of " + object_path;
    Handle space(H5Screate(H5S_SCALAR), H5Sclose, "creating dataspace of " + what);
    Handle attribute(
        H5Acreate2(object, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose, "creating " + what);
    Check(H5Awrite(attribute.get(), memory_type, value), "writing " + what);
  }

  const StorageOptions storage_;
  Handle string_type_;
  Handle file_;  // declared last: destroyed first, but every other object is closed by then
};

FileForm Form(const loop::RunHistory& h) { return {h.panel(), h.frames_subsampled()}; }

// The extents of `dims` in this history: K control steps along time, N_x cells along x, N_y rows
// along y (a panel).
std::vector<hsize_t> Extents(Dims dims, const loop::RunHistory& h) {
  std::vector<hsize_t> extents;
  for (std::string_view name : DimNames(dims, Form(h))) {
    extents.push_back(name == "time"         ? h.steps()
                      : name == "frame_time" ? h.frame_records()
                      : name == "y"          ? h.rows()
                                             : static_cast<std::size_t>(h.x.size()));
  }
  return extents;
}

// "K x N", "K", "N", "K x N_y x N_x", "K_f x N": the extents as the layout names them.
std::string ExtentNames(Dims dims, FileForm form) {
  std::string out;
  for (std::string_view name : DimNames(dims, form)) {
    const char* extent = name == "time"         ? "K"
                         : name == "frame_time" ? "K_f"
                         : name == "y"          ? "N_y"
                         : form.panel           ? "N_x"
                                                : "N";
    out += (out.empty() ? "" : " x ") + std::string(extent);
  }
  return out;
}

std::size_t ValueCount(const DatasetValues& values) {
  return std::visit(
      [](const auto& v) -> std::size_t {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string_view>) {
          return 1;
        } else {
          return v.size();
        }
      },
      values);
}

// Every numeric dataset of the layout written at the content's level has K, N or K x N values in
// this history.
void CheckHistory(const RunFileContent& content) {
  const FileForm form = Form(content.history);
  for (const DatasetLayout& d : RunFileDatasets()) {
    if (d.dims == Dims::kScalar || !DatasetWritten(d, content.level, form)) continue;
    std::size_t expected = 1;
    for (hsize_t extent : Extents(d.dims, content.history)) expected *= extent;
    const std::size_t actual = ValueCount(d.values(content));
    if (actual != expected) {
      throw std::runtime_error(std::string(d.path) + " has " + std::to_string(actual) +
                               " values, expected " + ExtentNames(d.dims, form) + " = " +
                               std::to_string(expected));
    }
  }
}

std::string_view ParentGroup(std::string_view path) {
  const std::size_t slash = path.rfind('/');
  return slash == 0 ? std::string_view("/") : path.substr(0, slash);
}

void WriteAttributes(RunFileWriter& w, hid_t object, const GroupLayout& group,
                     const RunFileContent& content) {
  const std::string object_path(group.path);
  for (const AttributeLayout& a : RunFileAttributes()) {
    if (a.object != group.path || !WrittenAt(a.levels, content.level)) continue;
    if (a.name == kEachMetric) {
      for (const auto& [name, value] : content.metrics)
        w.WriteDouble(object, object_path, name, value);
    } else if (a.type == ElementType::kInt64) {
      w.WriteInt64(object, object_path, std::string(a.name),
                   std::get<std::int64_t>(a.value(content)));
    } else {
      w.WriteString(object, object_path, std::string(a.name),
                    std::string(std::get<std::string_view>(a.value(content))));
    }
  }
}

// The dimension scales (/x, /time) by dimension name: open until every dataset is attached.
using Scales = std::map<std::string_view, Handle>;

void WriteDataset(RunFileWriter& w, const DatasetLayout& d, const RunFileContent& content,
                  Scales& scales) {
  const std::string path(d.path);
  const std::string units(d.units);
  const DatasetValues values = d.values(content);
  if (d.type == ElementType::kString) {
    w.WriteStringDataset(path, std::string(std::get<std::string_view>(values)), units.c_str());
    return;
  }
  const std::vector<hsize_t> extents = Extents(d.dims, content.history);
  const auto write = [&]() -> Handle {
    switch (StoredType(d, content.frames)) {
      case ElementType::kInt32:
        return w.WriteInt32s(path, std::get<std::span<const int>>(values).data(), extents,
                             units.c_str());
      case ElementType::kFloat32:
        return w.WriteFloats(path, std::get<std::span<const double>>(values), extents,
                             units.c_str());
      default:
        return w.WriteDoubles(path, std::get<std::span<const double>>(values).data(), extents,
                              units.c_str());
    }
  };
  Handle dataset = write();
  const std::vector<std::string_view> names = DimNames(d.dims, Form(content.history));
  if (names.size() == 1 && d.path.substr(1) == names[0]) {  // /x is the scale of x
    Check(H5DSset_scale(dataset.get(), std::string(names[0]).c_str()),
          "making " + path + " a dimension scale");
    scales.emplace(names[0], std::move(dataset));
    return;
  }
  for (unsigned dimension = 0; dimension < names.size(); ++dimension) {
    Check(H5DSattach_scale(dataset.get(), scales.at(names[dimension]).get(), dimension),
          "attaching dimension scale " + std::to_string(dimension) + " to " + path);
  }
}

// The bytes of the run file: the groups of the content's level in the layout's order, each with
// its attributes, then its datasets. `file_name` names the file in HDF5's messages; nothing is
// written there.
std::vector<char> BuildImage(const std::string& file_name, const RunFileContent& content) {
  RunFileWriter w(
      file_name, content.storage,
      content.level == config::OutputLevel::kFull ? kFullImageIncrement : kImageIncrement);
  {
    Scales scales;
    for (const GroupLayout& group : RunFileGroups()) {
      if (!GroupWrittenAt(group, content.level)) continue;
      const std::optional<Handle> created =
          group.path == "/" ? std::nullopt
                            : std::optional<Handle>(w.CreateGroup(std::string(group.path)));
      WriteAttributes(w, created ? created->get() : w.file(), group, content);
      for (const DatasetLayout& d : RunFileDatasets()) {
        if (ParentGroup(d.path) == group.path &&
            DatasetWritten(d, content.level, Form(content.history))) {
          WriteDataset(w, d, content, scales);
        }
      }
    }
  }  // every object handle is closed here, before the file
  return w.TakeImage(file_name);
}

std::string ErrnoText(int error) {
  return std::error_code(error, std::generic_category()).message();
}

// Creates `path` (exclusively: a temporary name is never reused) with `bytes`, synced to disk.
void WriteImage(const std::string& path, const std::vector<char>& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error("creating '" + path + "' failed: " + ErrnoText(errno));
  std::size_t written = 0;
  int error = 0;
  while (written < bytes.size() && error == 0) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
    } else if (n < 0 && errno != EINTR) {
      error = errno;
    } else if (n == 0) {
      error = EIO;
    }
  }
  // On disk before the rename: after a crash of the machine, the destination is the old file or
  // the whole new one, never an empty or partial file.
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) throw std::runtime_error("writing '" + path + "' failed: " + ErrnoText(error));
}

}  // namespace

void WriteRunFile(const std::string& path, const RunFileContent& content) {
  const std::string prefix = "cannot write run file '" + path + "': ";
  try {
    CheckHistory(content);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(prefix + e.what());
  }

  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code error;
    std::filesystem::create_directories(parent, error);
    if (error) {
      throw std::runtime_error(prefix + "cannot create directory '" + parent.string() +
                               "': " + error.message());
    }
  }

  const std::string temporary = common::TemporaryFileName(path);
  std::vector<char> image;
  try {
    // One lock for every HDF5 call of the process, shared with the readers; the disk is written
    // after it is released.
    const std::lock_guard<std::mutex> lock(common::hdf5::Hdf5Mutex());
    const QuietHdf5Errors quiet;
    image = BuildImage(temporary, content);  // all handles are closed when this returns or throws
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(prefix + e.what());
  }
  const auto remove_temporary = [&] {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
  };
  try {
    WriteImage(temporary, image);
  } catch (const std::runtime_error& e) {
    remove_temporary();
    throw std::runtime_error(prefix + e.what());
  } catch (...) {
    remove_temporary();
    throw;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::error_code error(errno, std::generic_category());
    remove_temporary();
    throw std::runtime_error(prefix + "renaming '" + temporary + "' failed: " + error.message());
  }
  try {
    common::SyncDirectory(parent.string());  // the rename itself survives a crash
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(prefix + e.what());
  }
}

}  // namespace curesim::io
