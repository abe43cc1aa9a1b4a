// `curesim layout`: the run-file layout (io/run_file_layout.hpp) as the Markdown tables that
// README.md and docs/interfaces.md carry between their markers (scripts/update-layout-docs.sh).
#include <iostream>

#include "commands.hpp"
#include "curesim/io/run_file_layout.hpp"

namespace curesim::app {

Command AddLayoutCommand(CLI::App& app) {
  CLI::App* layout = app.add_subcommand(
      "layout", "print the layout of the run files (datasets, dims, dtypes, units) as Markdown");
  return {layout, [] {
            std::cout << io::FormatRunFileLayoutMarkdown();
            return kExitOk;
          }};
}

}  // namespace curesim::app
