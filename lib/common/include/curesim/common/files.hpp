#pragma once
// Whole-file reading and writing, with the error channel each side needs.

#include <string>

namespace curesim::common {

// The whole of an input file. Throws InputError naming `path` when it is a directory ("is a
// directory, not a <what>"), cannot be opened or cannot be read.
std::string ReadInputFile(const std::string& path, const std::string& what);

// Writes `path` through a temporary file in the same directory and a rename, so that a reader
// sees the old file or the new one, never a part. Throws std::runtime_error naming `path`.
void WriteTextAtomically(const std::string& path, const std::string& text);

}  // namespace curesim::common
