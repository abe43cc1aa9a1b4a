#pragma once
// The one process-wide lock around HDF5 calls, shared by every translation unit of lib/src/io that
// calls HDF5 (the run-file writer, the comparison's reader and the run-file info reader). Internal:
// not a public header.
//
// The Debian HDF5 happens to be built thread-safe, but that is not guaranteed by the package, and
// the high-level dimension-scale calls (H5DSattach_scale, H5DSiterate_scales) are several library
// calls each, not atomic even in a thread-safe build. So a whole file write or read holds it.
#include <mutex>

namespace curesim::io::internal {

// An inline function's static local is one object in the whole program, whichever file calls it.
inline std::mutex& Hdf5Mutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace curesim::io::internal
