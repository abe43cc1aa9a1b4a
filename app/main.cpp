// curesim: the command line. Thin: parses arguments with CLI11 and calls the library.
//
// Exit codes: 0 success; 1 the run failed (non-finite state, solver failure, I/O failure);
// 2 bad input (usage, scenario, file not found). CLI11's own codes never leak out.
#include <iostream>

#include "commands.hpp"
#include "curesim/common/heap.hpp"
#include "curesim/config/load.hpp"
#include "curesim/loop/closed_loop.hpp"
#include "curesim/version.hpp"

namespace curesim::app {
namespace {
std::string g_command_line;
}  // namespace

const std::string& CommandLine() { return g_command_line; }

}  // namespace curesim::app

int main(int argc, char** argv) {
  using namespace curesim::app;
  // glibc's allocator settings and huge pages for the heap: page faults were a third of a run's
  // time on the development VM.
  curesim::common::SetUpHeap();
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
