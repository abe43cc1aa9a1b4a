#pragma once
// Runs the curesim executable in a shell for end-to-end tests: exit code, stdout, stderr.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace curesim::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A path as one shell word, in single quotes (for the paths tests make: none holds a quote).
// (Appending, because GCC 12 warns falsely, -Wrestrict, on "'" + s.)
inline std::string ShellWord(const std::filesystem::path& path) {
  std::string word(1, '\'');
  word.append(path.string()).push_back('\'');
  return word;
}

// `arguments` is appended to the executable's path as shell words.
inline CommandResult RunCuresim(const std::string& arguments, const std::filesystem::path& dir) {
  const auto out_path = dir / "stdout.txt";
  const auto err_path = dir / "stderr.txt";
  const std::string command = std::string(CURESIM_EXECUTABLE) + " " + arguments + " > '" +
                              out_path.string() + "' 2> '" + err_path.string() + "'";
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = ReadFile(out_path);
  result.err = ReadFile(err_path);
  return result;
}

// A fresh, empty directory for one test.
inline std::filesystem::path FreshDirectory(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("curesim-test-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

}  // namespace curesim::testing
