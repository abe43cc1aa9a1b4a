// Checks of output paths before a run (output_target.hpp).
#include "curesim/io/output_target.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "curesim/common/errors.hpp"

namespace curesim::io {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Reject(const std::string& path, const std::string& key,
                         const std::string& message) {
  throw common::InputError({{path, 0, 0, key, message}});
}

std::string ErrnoText(int error) {
  return std::error_code(error, std::generic_category()).message();
}

// The nearest ancestor of `path` that exists ("." for a relative path with none).
fs::path NearestExistingParent(const fs::path& path) {
  fs::path parent = path.parent_path();
  std::error_code error;
  while (!parent.empty() && !fs::exists(parent, error)) parent = parent.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

// The directory that will hold `path` (or `path` itself, `is_directory`) exists as a writable
// directory, or can be created below one.
void CheckParents(const std::string& path, const std::string& key, const fs::path& start) {
  const fs::path existing = NearestExistingParent(start);
  std::error_code error;
  if (!fs::is_directory(existing, error)) {
    Reject(path, key,
           std::string("cannot be created: '")
               .append(existing.string())
               .append("' is not a directory"));
  }
  if (::access(existing.c_str(), W_OK | X_OK) != 0) {
    const std::string why = ErrnoText(errno);
    Reject(path, key,
           std::string("cannot be written: directory '")
               .append(existing.string())
               .append("' is not writable (")
               .append(why)
               .append(")"));
  }
}

bool SameFile(const struct stat& a, const struct stat& b) {
  return a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

}  // namespace

void CheckRunFileTarget(const std::string& path, const std::string& key,
                        const std::vector<std::string>& input_files) {
  if (path.empty()) Reject(key, "", "the output path is empty");
  struct stat target {};
  if (::stat(path.c_str(), &target) == 0) {
    if (S_ISDIR(target.st_mode)) {
      Reject(path, key, "is a directory; the run file needs a file name");
    }
    if (!S_ISREG(target.st_mode)) {
      Reject(path, key, "exists and is not a regular file (a FIFO, device or socket)");
    }
    for (const std::string& input : input_files) {
      struct stat source {};
      if (::stat(input.c_str(), &source) == 0 && SameFile(source, target)) {
        Reject(
            path, key,
            std::string("is the input file '").append(input).append("'; it would be overwritten"));
      }
    }
  } else if (errno != ENOENT && errno != ENOTDIR) {  // ENOTDIR: CheckParents names the file

    Reject(path, key, std::string("cannot be checked: ").append(ErrnoText(errno)));
  }
  if (fs::path(path).filename().empty()) {
    Reject(path, key, "names a directory; the run file needs a file name");
  }
  CheckParents(path, key, fs::path(path));
}

void CheckOutputDirectory(const std::string& directory, const std::string& key) {
  if (directory.empty()) Reject(key, "", "the output directory is empty");
  std::error_code error;
  const fs::path path(directory);
  if (fs::exists(path, error) && !fs::is_directory(path, error)) {
    Reject(directory, key, "is not a directory");
  }
  // A trailing probe name makes the directory itself the first parent considered.
  CheckParents(directory, key, path / "probe");
}

void CheckPlainFileName(const std::string& name, const std::string& file, const std::string& key) {
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos ||
      name.find('\0') != std::string::npos) {
    std::string message = "= \"";
    message.append(name).append(
        "\" must be a plain file name (no '/', not '.' or '..'): the default output is "
        "results/<name>.h5");
    throw common::InputError({{file, 0, 0, key, message}});
  }
}

std::string CheckedRunOutputPath(const config::Scenario& scenario, const std::string& scenario_file,
                                 const std::string* explicit_path) {
  std::string path;
  std::string key;
  if (explicit_path != nullptr) {
    path = *explicit_path;
    key = "-o";
  } else if (!scenario.output.path.empty()) {
    path = scenario.output.path;
    key = "output.path";
  } else {
    CheckPlainFileName(scenario.name, scenario_file, "name");
    path = config::ResolvedOutputPath(scenario);
    key = "name";
  }
  CheckRunFileTarget(path, key, {scenario_file});
  return path;
}

}  // namespace curesim::io
