// SPDX-License-Identifier: MIT
// Text inside a JSON string: the commands' --json output carries paths a user
// chose, which may hold quotes, backslashes or control characters (RFC 8259 sec. 7).
#pragma once

#include <cmath>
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

// A JSON string literal, quotes included.
inline std::string json_quote(std::string_view text) { return '"' + json_escape(text) + '"'; }

// A number as JSON has them: JSON has no infinity or NaN, so those are null.
inline std::string json_number(double v, const char* format = "%.6g") {
  if (!std::isfinite(v)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

}  // namespace fabmark::cli
