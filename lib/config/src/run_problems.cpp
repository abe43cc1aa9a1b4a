// The distinct problems of a sweep's runs (run_problems.hpp).
#include "run_problems.hpp"

#include <algorithm>
#include <utility>

namespace curesim::config {

RunProblems::RunProblems(std::string sweep_file, std::vector<Origin> draw_origins)
    : sweep_file_(std::move(sweep_file)),
      draw_origins_(std::move(draw_origins)),
      draws_(draw_origins_.size()) {}

void RunProblems::Add(std::size_t run, std::size_t sample, std::vector<Diagnostic> diagnostics) {
  std::vector<bool> failed(draws_.size(), false);
  for (Diagnostic& d : diagnostics) {
    const std::size_t k = DrawAt(d);
    if (k == draws_.size()) {
      std::string text = d.Format();
      if (std::find(seen_.begin(), seen_.end(), text) != seen_.end()) continue;
      seen_.push_back(std::move(text));
      problems_.push_back(std::move(d));
      continue;
    }
    DrawFailure& failure = draws_[k];
    if (!failed[k]) {
      failed[k] = true;
      if (failure.runs++ == 0) {
        failure.run = run;
        failure.sample = sample;
      }
    }
    if (failure.run == run) failure.first.push_back(std::move(d));
  }
}

std::vector<Diagnostic> RunProblems::Take(std::size_t run_count) {
  for (DrawFailure& failure : draws_) {
    for (Diagnostic& d : failure.first) {
      d.message += " (drawn for sample " + std::to_string(failure.sample) + ", run " +
                   std::to_string(failure.run) + "; the draw fails in " +
                   std::to_string(failure.runs) + " of the " + std::to_string(run_count) + " runs)";
      problems_.push_back(std::move(d));
    }
    failure.first.clear();
  }
  return std::move(problems_);
}

std::size_t RunProblems::DrawAt(const Diagnostic& d) const {
  if (d.file != sweep_file_ || d.line == 0) return draws_.size();
  for (std::size_t k = 0; k < draw_origins_.size(); ++k) {
    if (draw_origins_[k].line == d.line && draw_origins_[k].column == d.column) return k;
  }
  return draws_.size();
}

}  // namespace curesim::config
