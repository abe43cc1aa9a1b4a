#pragma once
// The problems of a sweep's runs, each distinct one once (sweep_file.cpp resolves every run and
// adds its diagnostics here).
//
// A problem at a drawn value (the position of its distribution in `sample.draws`) belongs to the
// draw, and its text changes from run to run with the value. So each draw reports only the
// problems of the first run where it fails, followed by
//   (drawn for sample S, run R; the draw fails in N of the M runs)
// instead of one line per bad value.

#include <cstddef>
#include <string>
#include <vector>

#include "document.hpp"

namespace curesim::config {

class RunProblems {
 public:
  // `draw_origins`: where each draw's distribution is written in `sweep_file`.
  RunProblems(std::string sweep_file, std::vector<Origin> draw_origins);

  // The diagnostics of run `run`, made from sample `sample`.
  void Add(std::size_t run, std::size_t sample, std::vector<Diagnostic> diagnostics);

  // Every problem: the distinct ones in the order added, then the draws' in the order of the
  // draws. `run_count` is M above.
  std::vector<Diagnostic> Take(std::size_t run_count);

 private:
  struct DrawFailure {
    std::vector<Diagnostic> first;  // the problems of the first run where the draw fails
    std::size_t run = 0;
    std::size_t sample = 0;
    std::size_t runs = 0;  // how many runs it fails in
  };

  // The draw whose distribution is at the position of `d`, or draws_.size().
  std::size_t DrawAt(const Diagnostic& d) const;

  std::string sweep_file_;
  std::vector<Origin> draw_origins_;
  std::vector<DrawFailure> draws_;
  std::vector<Diagnostic> problems_;
  std::vector<std::string> seen_;  // the formatted problems_
};

}  // namespace curesim::config
