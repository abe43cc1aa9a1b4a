#pragma once
// A small tmpfs mounted on a directory for one test: a full disk (size) or a read-only file
// system (options "ro"). Needs root (CAP_SYS_ADMIN); `mounted()` is false otherwise and the test
// skips. Unmounted (lazily, so an open file cannot keep it) when the test ends.
#include <sys/mount.h>

#include <cerrno>
#include <filesystem>
#include <string>

namespace curesim::testing {

class TmpfsMount {
 public:
  TmpfsMount(const std::filesystem::path& dir, const std::string& options) : dir_(dir) {
    std::filesystem::create_directories(dir_);
    mounted_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, options.c_str()) == 0;
    if (!mounted_) error_ = errno;
  }
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;
  ~TmpfsMount() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }

  bool mounted() const { return mounted_; }
  // Remounts read-only, after files were put there.
  bool MakeReadOnly() {
    return ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }
  std::string why_not() const {
    return "cannot mount a tmpfs on " + dir_.string() + " (errno " + std::to_string(error_) +
           "; needs root)";
  }

 private:
  std::filesystem::path dir_;
  bool mounted_ = false;
  int error_ = 0;
};

}  // namespace curesim::testing
