#pragma once
// Where run files go, checked before any simulation: a target that cannot be written is bad
// input (common::InputError, exit 2) found in a second, not an I/O failure found after the whole
// run. `curesim run` and every sweep (the pool and `--index K` jobs) check through these.
//
// The checks create nothing; a missing directory is created by the writer (io::WriteRunFile), as
// long as its nearest existing ancestor is a writable directory.

#include <string>
#include <vector>

#include "curesim/config/scenario.hpp"

namespace curesim::io {

// The run file of `curesim run`: `explicit_path` (`-o`) when given, else
// config::ResolvedOutputPath. Throws common::InputError when:
// - `-o` is given but empty;
// - the default results/<name>.h5 is used and `name` is not a plain file name (it would put the
//   file outside results/), reported with `scenario_file` and the key `name`;
// - the path is not writable (CheckRunFileTarget), with the key `-o` or `output.path`.
// Returns the path the run writes.
std::string CheckedRunOutputPath(const config::Scenario& scenario, const std::string& scenario_file,
                                 const std::string* explicit_path);

// Throws common::InputError naming `path` (and `key`, `-o` or `output.path`) when a run file
// cannot be written there: it is a directory or another non-regular file (FIFO, device), it is
// one of `input_files` (the same file: same device and inode, whatever the path), a parent is a
// regular file, or the nearest existing parent directory is not writable (permissions, a
// read-only mount).
void CheckRunFileTarget(const std::string& path, const std::string& key,
                        const std::vector<std::string>& input_files);

// The same for a directory that will hold run files (a sweep's `-o DIR`): not empty, a directory
// or creatable below a writable one.
void CheckOutputDirectory(const std::string& directory, const std::string& key);

// Throws common::InputError (`file`, `key`) unless `name` can be used as one file name below a
// directory: not empty, not `.` or `..`, no `/` and no NUL.
void CheckPlainFileName(const std::string& name, const std::string& file, const std::string& key);

}  // namespace curesim::io
