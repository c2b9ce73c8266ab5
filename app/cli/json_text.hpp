// SPDX-License-Identifier: MIT
// Text inside a JSON string: the commands' --json output carries paths a user
// chose, which may hold quotes, backslashes or control characters (RFC 8259 sec. 7).
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace fabmark::cli {

inline std::string json_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char u[8];
      std::snprintf(u, sizeof u, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += u;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace fabmark::cli
