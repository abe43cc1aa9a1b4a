// Whole-file reading and writing.
#include "curesim/common/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "curesim/common/errors.hpp"
#include "curesim/common/temporary_files.hpp"

namespace curesim::common {

namespace fs = std::filesystem;

namespace {

// "a FIFO", "a character device", ...: what a path is when it is not a regular file.
std::string FileType(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

[[noreturn]] void Refuse(const std::string& path, const std::string& message) {
  throw InputError({{path, 0, 0, "", message}});
}

void CheckRegularFile(const std::string& path, const std::string& what, const struct stat& info,
                      std::size_t max_bytes) {
  if (S_ISDIR(info.st_mode)) Refuse(path, "is a directory, not a " + what);
  if (!S_ISREG(info.st_mode)) {
    Refuse(path, "is not a regular file (" + FileType(info.st_mode) + "); expected a " + what);
  }
  if (static_cast<std::uintmax_t>(info.st_size) > max_bytes) {
    Refuse(path,
           "is " + std::to_string(info.st_size) + " bytes; at most " + std::to_string(max_bytes));
  }
}

}  // namespace

std::string ReadInputFile(const std::string& path, const std::string& what, std::size_t max_bytes) {
  // The type is checked before the file is opened, and opening never blocks: a FIFO would wait
  // for a writer, a device such as /dev/zero never ends.
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) Refuse(path, "cannot open file");
  CheckRegularFile(path, what, info, max_bytes);
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) Refuse(path, "cannot open file");
  std::string text;
  try {
    if (::fstat(fd, &info) != 0) Refuse(path, "cannot read file");
    CheckRegularFile(path, what, info, max_bytes);  // the path may name another file by now
    // Room for the size fstat gave and one byte more, which tells a file that grew since; a
    // file that did grows the buffer, up to one byte more than the cap. (Not the cap's size up
    // front: zeroing 1 MiB for a 2 KiB scenario was a measurable part of a run.)
    const std::size_t limit = max_bytes + 1;
    text.resize(std::min(limit, static_cast<std::size_t>(info.st_size) + 1));
    std::size_t size = 0;
    for (;;) {
      if (size == text.size()) {
        if (size >= limit) break;
        text.resize(std::min(limit, 2 * size));
      }
      const ssize_t n = ::read(fd, text.data() + size, text.size() - size);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) Refuse(path, "cannot read file");
      if (n == 0) break;
      size += static_cast<std::size_t>(n);
    }
    if (size > max_bytes) Refuse(path, "is more than " + std::to_string(max_bytes) + " bytes");
    text.resize(size);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  return text;
}

void WriteTextAtomically(const std::string& path, const std::string& text) {
  const std::string temporary = TemporaryFileName(path);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw std::runtime_error("cannot write '" + path + "'");
    }
  }
  std::error_code error;
  try {
    SyncFile(temporary);  // before the rename: a crash must not leave an empty file at `path`
  } catch (const std::runtime_error& e) {
    fs::remove(temporary, error);
    throw std::runtime_error("cannot write '" + path + "': " + e.what());
  }
  fs::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw std::runtime_error("cannot write '" + path + "': " + error.message());
  }
  SyncDirectory(fs::path(path).parent_path().string());
}

}  // namespace curesim::common
