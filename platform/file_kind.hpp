// SPDX-License-Identifier: MIT
// Checks on a path before fabmark reads it or writes it: only regular files are
// read or replaced (a FIFO would block a reader for ever, and replacing a device
// node or a FIFO with a regular file breaks whoever uses it), and a report folder
// or an output file is known to be writable before the long work that fills it.
#pragma once

#include <sys/types.h>

#include <string>

#include "platform/status.hpp"

namespace fabmark {

// "a FIFO", "a directory", "a character device", ...: for messages.
const char* file_kind(mode_t mode) noexcept;

// The folder part of a path ("." for a bare name).
std::string directory_of(const std::string& path);

// The extension after the last '.' of the last path component, in lower case
// ("" when there is none: "v1.2/model" has none).
std::string lower_extension(const std::string& path);

// The failed call `what` on `path`, with errno's text: not_found for ENOENT,
// io_error otherwise. Call right after the failure, before errno changes.
Status errno_status(const char* what, const std::string& path);

// Where a write to `path` lands. A symbolic link is written through: the result
// is its target, so the link stays and points at the new content (replacing the
// link itself would leave its target stale). A dangling link is refused, as is
// an existing destination that is not a regular file (device, FIFO, directory).
Result<std::string> output_destination(const std::string& path);

// output_destination, and the folder it lands in exists and is writable: call it
// before long work whose result goes to `path`.
Status check_output_file(const std::string& path);

// A report folder: created when missing (its parent must exist); an existing one
// must be a writable directory, and an empty one unless `replace` (`--force`),
// so a run never replaces the files of an earlier one without being asked.
Status prepare_report_folder(const std::string& dir, bool replace);

// Removes the `NAME.tmp.XXXXXX` files an interrupted write_file_atomic left
// beside `path` (a killed process cannot clean up). Only those older than
// `min_age_s` go, so the temporary file of a write still running in another
// process is never taken from under it. Returns how many were removed.
Result<int> remove_stale_temporaries(const std::string& path, double min_age_s);

}  // namespace fabmark
