#pragma once
// Whole-file reading and writing, with the error channel each side needs.

#include <cstddef>
#include <string>

namespace curesim::common {

// The largest input file read: scenario, sweep and tolerance files are a few kilobytes.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{1} << 20;

// The whole of an input file, a regular file of at most `max_bytes`. Throws InputError naming
// `path` when it is a directory ("is a directory, not a <what>"), not a regular file (a FIFO, a
// device: "is not a regular file"), larger ("is N bytes; at most M"), cannot be opened or cannot
// be read. Never blocks on a FIFO.
std::string ReadInputFile(const std::string& path, const std::string& what,
                          std::size_t max_bytes = kMaxInputFileBytes);

// Writes `path` through a temporary file in the same directory and a rename, so that a reader
// sees the old file or the new one, never a part. Throws std::runtime_error naming `path`.
void WriteTextAtomically(const std::string& path, const std::string& text);

}  // namespace curesim::common
