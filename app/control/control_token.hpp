// SPDX-License-Identifier: MIT
// The control page's bearer token: what a client on another machine must send to
// use the API when the page listens beyond loopback.
#pragma once

#include <string>
#include <string_view>

#include "platform/status.hpp"

namespace fabmark::control {

// The token at `path`, or a new one (256 random bits from getrandom(2), as 64
// hex digits) written there with mode 0600 if the file does not exist;
// `created` says which. An existing file must be a regular file that only its
// owner can read (a token others can read is refused, with the chmod to run),
// holding one line of 16 to 256 printable characters.
Result<std::string> load_or_create_token(const std::string& path, bool& created);

// Whether `given` is `expected`, in a time that depends on their lengths only:
// no early exit at the first differing byte (a timing side channel).
bool tokens_equal(std::string_view given, std::string_view expected) noexcept;

// The token of an "Authorization: Bearer TOKEN" header value; empty if it has none.
std::string_view bearer_token(std::string_view authorization) noexcept;

}  // namespace fabmark::control
