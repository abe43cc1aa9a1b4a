// libFuzzer target: arbitrary bytes as a sweep file whose base scenario is a small valid file next
// to it. Any input must end in a Sweep or an InputError (see scenario_fuzz.cpp). The sweep file is
// read from disk (sweeps resolve their scenario relative to the file), in a directory of its own.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "curesim/common/errors.hpp"
#include "curesim/config/sweep_file.hpp"

namespace {

std::filesystem::path Directory() {
  static const std::filesystem::path directory = [] {
    const auto d = std::filesystem::temp_directory_path() /
                   ("curesim-sweep-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::ofstream(d / "base.yaml") << "name: base\ntime: {t_end: 1.0}\n";
    return d;
  }();
  return directory;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = Directory() / "sweep.yaml";
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    (void)curesim::config::LoadSweepFile(path.string());
  } catch (const curesim::common::InputError&) {
  }
  return 0;
}
