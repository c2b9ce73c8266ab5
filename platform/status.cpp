// SPDX-License-Identifier: MIT
#include "platform/status.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace fabmark {

std::string_view to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::ok: return "ok";
    case ErrorCode::invalid_argument: return "invalid argument";
    case ErrorCode::parse_error: return "parse error";
    case ErrorCode::out_of_range: return "out of range";
    case ErrorCode::not_found: return "not found";
    case ErrorCode::io_error: return "i/o error";
    case ErrorCode::timeout: return "timeout";
    case ErrorCode::device_lost: return "device lost";
    case ErrorCode::busy: return "busy";
    case ErrorCode::unsupported: return "unsupported";
    case ErrorCode::ambiguous: return "ambiguous";
    case ErrorCode::cancelled: return "cancelled";
    case ErrorCode::internal: return "internal error";
  }
  return "unknown error";
}

Status Status::verror(ErrorCode code, const char* format, va_list args) noexcept {
  Status s;
  s.code_ = code == ErrorCode::ok ? ErrorCode::internal : code;
  const int n = std::vsnprintf(s.message_, kMessageCapacity, format, args);
  if (n < 0) {
    s.length_ = 0;
    s.message_[0] = '\0';
  } else if (static_cast<std::size_t>(n) >= kMessageCapacity) {
    // Mark the cut so nobody mistakes a truncated message for the whole story.
    std::memcpy(s.message_ + kMessageCapacity - 4, "...", 4);
    s.length_ = kMessageCapacity - 1;
  } else {
    s.length_ = static_cast<std::size_t>(n);
  }
  return s;
}

Status Status::error(ErrorCode code, const char* format, ...) noexcept {
  va_list args;
  va_start(args, format);
  Status s = verror(code, format, args);
  va_end(args);
  return s;
}

Status& Status::prefix(const char* format, ...) noexcept {
  char head[kMessageCapacity];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(head, sizeof head, format, args);
  va_end(args);
  if (n <= 0) return *this;
  // Shift the message right and copy the prefix in front; whatever falls off the
  // end is cut, marked with "..." like any other truncation.
  const std::size_t old_len = length_;
  const std::size_t head_len = std::min<std::size_t>(static_cast<std::size_t>(n), kMessageCapacity - 1);
  const std::size_t keep = std::min(old_len, kMessageCapacity - 1 - head_len);
  std::memmove(message_ + head_len, message_, keep);
  std::memcpy(message_, head, head_len);
  length_ = head_len + keep;
  message_[length_] = '\0';
  if (keep < old_len || head_len < static_cast<std::size_t>(n)) std::memcpy(message_ + kMessageCapacity - 4, "...", 4);
  return *this;
}

}  // namespace fabmark
