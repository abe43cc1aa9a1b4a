// Temporary files for atomic writes (temporary_files.hpp).
#include "curesim/common/temporary_files.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <climits>
#include <filesystem>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace curesim::common {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kMarker = ".tmp-";

std::string ThisHost() {
  char name[HOST_NAME_MAX + 1] = {};
  if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "unknown-host";
  return name;
}

std::string ErrnoText(int error) {
  return std::error_code(error, std::generic_category()).message();
}

// fsync of what `path` opens (`flags`); the errno of the failure, 0 on success.
int Sync(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return errno;
  const int synced = ::fsync(fd) == 0 ? 0 : errno;
  const int closed = ::close(fd) == 0 ? 0 : errno;
  return synced != 0 ? synced : closed;
}

bool ParseNumber(std::string_view text, long long& value) {
  if (text.empty()) return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

// The pid of a temporary `NAME.tmp-HOST-PID-N` written on `host`; 0 when the name is not one.
pid_t WriterOnHost(std::string_view name, std::string_view host) {
  const std::size_t marker = name.rfind(kMarker);
  if (marker == std::string_view::npos || marker == 0) return 0;
  std::string_view tail = name.substr(marker + kMarker.size());  // HOST-PID-N
  const std::size_t counter_dash = tail.rfind('-');
  if (counter_dash == std::string_view::npos) return 0;
  const std::size_t pid_dash = tail.substr(0, counter_dash).rfind('-');
  if (pid_dash == std::string_view::npos) return 0;
  long long pid = 0, counter = 0;
  if (tail.substr(0, pid_dash) != host ||
      !ParseNumber(tail.substr(pid_dash + 1, counter_dash - pid_dash - 1), pid) ||
      !ParseNumber(tail.substr(counter_dash + 1), counter) || pid <= 0 || pid > INT_MAX) {
    return 0;
  }
  return static_cast<pid_t>(pid);
}

bool IsRunning(pid_t pid) { return ::kill(pid, 0) == 0 || errno == EPERM; }

}  // namespace

std::string TemporaryFileName(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  static const std::string host = ThisHost();
  return path + std::string(kMarker) + host + "-" + std::to_string(::getpid()) + "-" +
         std::to_string(++counter);
}

void SyncFile(const std::string& path) {
  if (const int error = Sync(path, O_RDONLY); error != 0) {
    throw std::runtime_error("syncing '" + path + "' to disk failed: " + ErrnoText(error));
  }
}

void SyncDirectory(const std::string& directory) {
  const std::string path = directory.empty() ? "." : directory;
  const int error = Sync(path, O_RDONLY | O_DIRECTORY);
  if (error != 0 && error != EINVAL && error != ENOTSUP) {
    throw std::runtime_error("syncing directory '" + path + "' failed: " + ErrnoText(error));
  }
}

std::size_t RemoveStaleTemporaryFiles(const std::string& directory) {
  // readdir, not std::filesystem's iterator: a run's output directory may hold thousands of files
  // (a sweep's, /tmp), and only names with the marker need a path; the iterator builds one per
  // entry (3.4M instructions for the 1,000 entries of this machine's /tmp).
  const std::string parent = directory.empty() ? "." : directory;
  DIR* const listing = ::opendir(parent.c_str());
  if (listing == nullptr) return 0;
  const std::string host = ThisHost();
  std::size_t removed = 0;
  while (const dirent* entry = ::readdir(listing)) {
    const std::string_view name(entry->d_name);
    if (name.find(kMarker) == std::string_view::npos) continue;
    const pid_t pid = WriterOnHost(name, host);
    if (pid == 0 || pid == ::getpid() || IsRunning(pid)) continue;
    const fs::path path = fs::path(parent) / name;
    std::error_code ignored;
    if (!fs::is_regular_file(path, ignored)) continue;
    if (fs::remove(path, ignored)) ++removed;
  }
  ::closedir(listing);
  return removed;
}

}  // namespace curesim::common
