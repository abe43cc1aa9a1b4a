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
  static std::atomic<unsigned long> counter{0};
  const std::string temporary =
      path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(++counter);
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
  fs::rename(temporary, path, error);
  if (error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw std::runtime_error("cannot write '" + path + "': " + error.message());
  }
}

}  // namespace curesim::common
