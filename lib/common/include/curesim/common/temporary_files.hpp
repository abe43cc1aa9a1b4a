#pragma once
// Temporary files that become their destination by a rename, and the cleanup of those a killed
// writer left behind.
//
// A temporary is named `PATH.tmp-HOST-PID-N`: in the destination's directory (a rename within
// one file system is atomic), with the writer's host name and process id so that a later writer
// can tell a leftover of a dead process (same host, no such process) from a file another process
// is writing right now, on this host or, on a shared file system, on another one.

#include <cstddef>
#include <string>

namespace curesim::common {

// `PATH.tmp-HOST-PID-N`, N counting the temporaries of this process.
std::string TemporaryFileName(const std::string& path);

// fsync of the file's data and metadata, so that a rename after it never exposes an empty or
// partial file after a crash of the machine. Throws std::runtime_error naming `path`.
void SyncFile(const std::string& path);

// fsync of a directory, so that a rename in it is durable. File systems that cannot sync a
// directory (EINVAL) are accepted; other failures throw std::runtime_error naming `directory`.
void SyncDirectory(const std::string& directory);

// Removes the temporaries in `directory` written by processes of this host that no longer run
// (kill -9, a crash of the node's job); leaves those of live processes and of other hosts.
// Returns how many were removed; a directory that does not exist has none. Best effort: a file
// that cannot be removed is left.
std::size_t RemoveStaleTemporaryFiles(const std::string& directory);

}  // namespace curesim::common
