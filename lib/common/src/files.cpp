// Whole-file reading and writing.
#include "curesim/common/files.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "curesim/common/errors.hpp"
#include "curesim/common/temporary_files.hpp"

namespace curesim::common {

namespace fs = std::filesystem;

std::string ReadInputFile(const std::string& path, const std::string& what) {
  std::error_code error;
  if (fs::is_directory(path, error)) {
    throw InputError({{path, 0, 0, "", "is a directory, not a " + what}});
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({{path, 0, 0, "", "cannot open file"}});
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError({{path, 0, 0, "", "cannot read file"}});
  return text.str();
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
