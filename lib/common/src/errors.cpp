// Formatting of diagnostics.
#include "curesim/common/errors.hpp"

namespace curesim::common {
namespace {

std::string FormatAll(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) {
    if (!out.empty()) out += '\n';
    out += d.Format();
  }
  return out;
}

}  // namespace

std::string Diagnostic::Format() const {
  std::string out = file;
  if (line > 0) {
    out.append(":").append(std::to_string(line)).append(":").append(std::to_string(column));
  }
  out.append(": ");
  if (!key_path.empty()) out.append(key_path).append(message.starts_with("= ") ? " " : ": ");
  return out.append(message);
}

InputError::InputError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(FormatAll(diagnostics)), diagnostics_(std::move(diagnostics)) {}

}  // namespace curesim::common
