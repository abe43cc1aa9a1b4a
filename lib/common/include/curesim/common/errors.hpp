#pragma once
// The two error channels of curesim (docs/style.md): bad input, which the command line maps to
// exit code 2, and a failed run (non-finite state or estimate), exit code 1. Algorithm outcomes
// (a solver's iteration limit, a fallback) are not errors: they are data, recorded per step.

#include <stdexcept>
#include <string>
#include <vector>

namespace curesim::common {

// One diagnostic. `line` and `column` are 1-based; 0 when no position is known (a default value).
struct Diagnostic {
  std::string file;
  int line = 0;
  int column = 0;
  std::string key_path;
  std::string message;

  // `FILE:LINE:COL: key.path: message` (position omitted when unknown). A message about a value
  // starts with `= value` and follows the key path after a space instead of a colon:
  // `s.yaml:3:17: actuator.velocity_max = -1 must be > 0`.
  std::string Format() const;
};

// Bad input: every diagnostic found, reported at once.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

// A non-finite plant state or estimate: the run failed. The message says where.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace curesim::common
