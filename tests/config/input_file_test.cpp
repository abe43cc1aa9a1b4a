// Input files are regular files of bounded size: common::ReadInputFile refuses, without blocking,
// FIFOs, devices and directories, and files above its cap.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "curesim/common/errors.hpp"
#include "curesim/common/files.hpp"
#include "support/command.hpp"
#include "support/test_directory.hpp"

namespace curesim::common {
namespace {

using testing::TestDirectory;
using testing::WriteFile;

std::string ReadErrors(const std::string& path, std::size_t max_bytes = kMaxInputFileBytes) {
  try {
    ReadInputFile(path, "scenario file", max_bytes);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(InputFile, ReadsARegularFileWhole) {
  TestDirectory dir("input-file-regular");
  WriteFile(dir / "a.yaml", "name: a\n");
  EXPECT_EQ(ReadInputFile((dir / "a.yaml").string(), "scenario file"), "name: a\n");
  EXPECT_EQ(ReadInputFile((dir / "a.yaml").string(), "scenario file", 8), "name: a\n");
}

TEST(InputFile, FifoIsRefusedWithoutBlocking) {
  TestDirectory dir("input-file-fifo");
  const std::string fifo = (dir / "fifo.yaml").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(ReadErrors(fifo), fifo + ": is not a regular file (a FIFO); expected a scenario file");
}

TEST(InputFile, DevicesAndDirectoriesAreRefused) {
  EXPECT_EQ(ReadErrors("/dev/zero"),
            "/dev/zero: is not a regular file (a character device); expected a scenario file");
  EXPECT_EQ(ReadErrors("/dev/null"),
            "/dev/null: is not a regular file (a character device); expected a scenario file");
  EXPECT_EQ(ReadErrors("/tmp"), "/tmp: is a directory, not a scenario file");
  EXPECT_EQ(ReadErrors("/nonexistent/a.yaml"), "/nonexistent/a.yaml: cannot open file");
}

TEST(InputFile, FileAboveTheCapIsRefusedBeforeItIsRead) {
  TestDirectory dir("input-file-large");
  const std::filesystem::path path = dir / "large.yaml";
  WriteFile(path, "");
  std::filesystem::resize_file(path, std::uintmax_t{5} << 30);  // sparse: 5 GiB of nothing
  EXPECT_EQ(ReadErrors(path.string()), path.string() + ": is 5368709120 bytes; at most 1048576");
  WriteFile(path, "name: a\n");
  EXPECT_EQ(ReadErrors(path.string(), 7), path.string() + ": is 8 bytes; at most 7");
}

}  // namespace
}  // namespace curesim::common
