#pragma once
// A fresh directory for one test, private to this process: several build trees may run the same
// suite at the same time, and ctest runs tests in parallel. Removed when the test passes; kept
// for inspection when it fails.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

#include "support/command.hpp"

namespace curesim::testing {

class TestDirectory {
 public:
  explicit TestDirectory(const std::string& name)
      : path_(FreshDirectory(name + "-" + std::to_string(::getpid()))) {}
  TestDirectory(const TestDirectory&) = delete;
  TestDirectory& operator=(const TestDirectory&) = delete;
  ~TestDirectory() {
    if (::testing::Test::HasFailure()) return;
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace curesim::testing
