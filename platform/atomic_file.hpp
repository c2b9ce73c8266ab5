// SPDX-License-Identifier: MIT
// Writing a file so that a crash or a full disk never leaves a half-written one
// where a good one was: write to a temporary file beside it, fsync, rename, fsync
// the directory.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "platform/status.hpp"

namespace fabmark {

// The destination must be a regular file or absent: a device node, a FIFO or a
// directory is refused, never replaced. A symbolic link is written through (its
// target is replaced, the link kept); a dangling one is refused. Temporary files
// an interrupted write left beside the destination (NAME.tmp.XXXXXX, older than
// a minute) are removed first.
// `mode`: the file's permissions (0600 for a secret).
Status write_file_atomic(const std::string& path, std::span<const unsigned char> bytes, unsigned mode = 0644);
Status write_file_atomic(const std::string& path, std::string_view text, unsigned mode = 0644);

// Reads a whole file, refusing files larger than max_bytes (bad input must never
// make us allocate without bound) and anything that is not a regular file before
// opening it (a FIFO would block the read for ever).
Result<std::string> read_file(const std::string& path, std::size_t max_bytes = std::size_t{1} << 30);

}  // namespace fabmark
