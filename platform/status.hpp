// SPDX-License-Identifier: MIT
// Status and Result<T>: the error type of every fabmark interface.
//
// A Status carries a code a program can branch on and a message a person can act
// on ("bunny.ply: element 'vertex': declared 10000000000 entries but the file has
// 3120 bytes left"). The message lives in a fixed inline buffer so that creating,
// copying or returning a Status never touches the heap: the real-time path reports
// timeouts and device errors through the same type without allocating.
#pragma once

#include <cstdarg>
#include <cstddef>
#include <optional>
#include <string_view>
#include <utility>

namespace fabmark {

enum class ErrorCode {
  ok = 0,
  invalid_argument,  // bad input from a file, a flag or a caller
  parse_error,       // a file's syntax or structure is wrong
  out_of_range,      // a value outside what is allowed (index, count, size)
  not_found,         // a file, device, key or object that is not there
  io_error,          // a read, write or system call failed
  timeout,           // a deadline passed before the event
  device_lost,       // the device disappeared (ENODEV) and must be reopened
  busy,              // try again later (EBUSY, EAGAIN)
  unsupported,       // the device or file asks for what fabmark does not do
  ambiguous,         // more than one answer fits equally well
  cancelled,         // stopped on request (a signal, the user) before it finished
  internal,          // a bug: an invariant did not hold
};

std::string_view to_string(ErrorCode code) noexcept;

class [[nodiscard]] Status {
 public:
  static constexpr std::size_t kMessageCapacity = 240;

  constexpr Status() noexcept = default;
  static Status ok() noexcept { return Status{}; }

  // printf-style message; truncated (with "...") if longer than the buffer.
  [[gnu::format(printf, 2, 3)]] static Status error(ErrorCode code, const char* format, ...) noexcept;
  static Status verror(ErrorCode code, const char* format, va_list args) noexcept;

  [[nodiscard]] bool is_ok() const noexcept { return code_ == ErrorCode::ok; }
  explicit operator bool() const noexcept { return is_ok(); }
  [[nodiscard]] ErrorCode code() const noexcept { return code_; }
  [[nodiscard]] std::string_view message() const noexcept { return {message_, length_}; }
  [[nodiscard]] const char* c_str() const noexcept { return message_; }

  // Prefixes context ("rig.yaml: ") to the message, keeping the code.
  [[gnu::format(printf, 2, 3)]] Status& prefix(const char* format, ...) noexcept;

 private:
  ErrorCode code_ = ErrorCode::ok;
  std::size_t length_ = 0;
  char message_[kMessageCapacity] = {};
};

// A value or the Status that explains why there is none.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Status status) : status_(status) {      // NOLINT(google-explicit-constructor)
    if (status_.is_ok()) status_ = Status::error(ErrorCode::internal, "Result built from an ok Status without a value");
  }

  [[nodiscard]] bool is_ok() const noexcept { return value_.has_value(); }
  explicit operator bool() const noexcept { return is_ok(); }
  [[nodiscard]] const Status& status() const noexcept { return status_; }

  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace fabmark

// Returns the Status of an expression from the enclosing function when it failed.
#define FABMARK_TRY(expr)                                         \
  do {                                                            \
    ::fabmark::Status fabmark_try_status_ = (expr);               \
    if (!fabmark_try_status_.is_ok()) return fabmark_try_status_; \
  } while (0)
