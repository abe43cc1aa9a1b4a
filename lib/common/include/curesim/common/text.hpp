#pragma once
// Text forms shared by the file formats, messages and command lines.

#include <string>

namespace curesim::common {

// The shortest text that reads back as the same double (std::to_chars): 0.1, 1e-09, 300.
std::string ShortestText(double value);

// A word as a POSIX shell reads it back: unchanged when it holds only word characters
// (letters, digits, `_-+=./,:@%`), otherwise single-quoted.
std::string ShellQuote(const std::string& word);

}  // namespace curesim::common
