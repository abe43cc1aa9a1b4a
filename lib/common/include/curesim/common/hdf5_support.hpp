#pragma once
// Helpers for the areas that call HDF5 (the run files in io, an absorption image in config), which
// alone link it: the one process-wide lock around HDF5 calls, errors turned into exceptions naming
// the object, RAII handles, and HDF5's automatic error printing switched off for a scope.
#include <hdf5.h>

#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

namespace curesim::common::hdf5 {

// The lock every HDF5 call is made under. The Debian HDF5 happens to be built thread-safe, but that
// is not guaranteed by the package, and the high-level dimension-scale calls (H5DSattach_scale,
// H5DSiterate_scales) are several library calls each, not atomic even in a thread-safe build. So a
// whole file write or read holds it. An inline function's static local is one object in the whole
// program, whichever file calls it.
inline std::mutex& Hdf5Mutex() {
  static std::mutex mutex;
  return mutex;
}

// An HDF5 call failed; the message names the object and HDF5's own reason.
class Hdf5Failure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The most specific message on HDF5's error stack (where the failure was detected), then clears
// the stack so the next failure starts clean.
inline std::string TakeHdf5ErrorMessage() {
  std::string message;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* error, void* data) -> herr_t {
        if (n == 0 && error != nullptr) {
          *static_cast<std::string*>(data) =
              std::string(error->func_name ? error->func_name : "?") + ": " +
              (error->desc ? error->desc : "unknown error");
        }
        return 0;
      },
      &message);
  H5Eclear2(H5E_DEFAULT);
  return message;
}

[[noreturn]] inline void ThrowHdf5Failure(const std::string& what) {
  const std::string detail = TakeHdf5ErrorMessage();
  throw Hdf5Failure(what + " failed" + (detail.empty() ? "" : " (" + detail + ")"));
}

inline void Check(herr_t status, const std::string& what) {
  if (status < 0) ThrowHdf5Failure(what);
}

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);

  Handle(hid_t id, Closer closer, const std::string& what) : id_(id), closer_(closer) {
    if (id_ < 0) ThrowHdf5Failure(what);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id_ >= 0) closer_(id_);  // error path only: a failed close cannot be reported here
  }

  hid_t get() const { return id_; }

  // Closing a file is where buffered metadata and chunks are flushed: check it.
  void Close(const std::string& what) { Check(closer_(std::exchange(id_, H5I_INVALID_HID)), what); }

 private:
  hid_t id_;
  Closer closer_;
};

// Saves HDF5's automatic error printing, switches it off, and on scope exit clears the error
// stack and restores the printing; errors are reported through exceptions instead.
class QuietHdf5Errors {
 public:
  QuietHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  QuietHdf5Errors(const QuietHdf5Errors&) = delete;
  QuietHdf5Errors& operator=(const QuietHdf5Errors&) = delete;
  ~QuietHdf5Errors() {
    H5Eclear2(H5E_DEFAULT);
    H5Eset_auto2(H5E_DEFAULT, function_, data_);
  }

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

}  // namespace curesim::common::hdf5
