// curesim: the command line. Thin: parses arguments with CLI11 and calls the library.
//
// Exit codes: 0 success; 1 the run failed (non-finite state, solver failure, I/O failure);
// 2 bad input (usage, scenario, file not found). CLI11's own codes never leak out.
#include <malloc.h>
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <iostream>

#include "commands.hpp"
#include "curesim/config/load.hpp"
#include "curesim/loop/closed_loop.hpp"
#include "curesim/version.hpp"

namespace curesim::app {
namespace {
std::string g_command_line;

// A page fault costs about 10 us on the development VM, a transparent huge page about 130 us for
// its 2 MiB (512 pages; docs/notes/performance-history.md): a run's heap pages were a good part of
// its faults. Grows the heap (brk) once by kHugeHeapBytes, below M_MMAP_THRESHOLD so that glibc
// takes it from the heap, and marks its whole 2 MiB ranges for huge pages; the block is then
// freed into the heap's top, and a spacer holds the part before the first huge page, so that
// what the run allocates next comes from huge pages. The reserve is virtual until touched; where
// madvise fails (no THP) everything is as before.
constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
constexpr std::size_t kHugeHeapBytes = std::size_t{30} << 20;

void BackHeapWithHugePages() {
  auto* const block = static_cast<char*>(std::malloc(kHugeHeapBytes));
  if (block == nullptr) return;
  const auto address = reinterpret_cast<std::uintptr_t>(block);
  const std::uintptr_t begin = (address + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
  const std::uintptr_t end = (address + kHugeHeapBytes) & ~(kHugePageBytes - 1);
  std::free(block);
  if (end <= begin || madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE) != 0) {
    return;
  }
  // glibc's chunk for a request of r bytes is r + 8 rounded up to 16: a request of gap - 8 takes
  // the top's first gap bytes, so the top starts at `begin`. Never freed (untouched but its
  // first page); if glibc placed it elsewhere it is of no use and given back.
  const std::size_t gap = begin - address;
  if (gap < 64) return;
  void* const spacer = std::malloc(gap - 8);
  if (spacer != block) std::free(spacer);
}
}  // namespace

const std::string& CommandLine() { return g_command_line; }

}  // namespace curesim::app

int main(int argc, char** argv) {
  using namespace curesim::app;
  // Blocks up to 32 MiB from the heap, and freed memory kept up to 64 MiB: by default glibc maps
  // each block over 128 KiB (HDF5's filter buffers, a chunk each) apart and unmaps it when freed,
  // so every such block's pages fault in again; page faults were a third of a run's time here.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  BackHeapWithHugePages();
  for (int i = 0; i < argc; ++i) g_command_line += (i > 0 ? " " : "") + std::string(argv[i]);

  CLI::App app{"curesim: simulate, estimate and control UV curing with a moving source"};
  app.require_subcommand(1);
  // One line per subcommand (clang-format packs five or more into columns).
  // clang-format off
  const std::vector<Command> commands{
      AddRunCommand(app),
      AddCheckCommand(app),
      AddCompareCommand(app),
      AddSweepCommand(app),
      AddLayoutCommand(app),
  };
  // clang-format on
  // Provenance of the binary, as the run files record it (/@software_version, /@git_commit).
  app.set_version_flag("--version", std::string(curesim::kSoftwareName) + " " +
                                        curesim::kSoftwareVersion + " (git " + curesim::kGitCommit +
                                        ")");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "curesim: " << e.what() << "\nrun 'curesim --help' for usage\n";
    return kExitBadInput;
  }

  try {
    for (const Command& command : commands) {
      if (command.subcommand->parsed()) return command.run();
    }
  } catch (const curesim::common::InputError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << "curesim: " << d.Format() << "\n";
    return kExitBadInput;
  } catch (const curesim::common::NumericalError& e) {
    std::cerr << "curesim: run failed: " << e.what() << "\n";
    return kExitRunFailed;
  } catch (const std::exception& e) {
    std::cerr << "curesim: " << e.what() << "\n";
    return kExitRunFailed;
  }
  return kExitBadInput;
}
