// SPDX-License-Identifier: MIT
#include "app/control/control_token.hpp"

#include <sys/random.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstdint>

#include "platform/atomic_file.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::control {

namespace {

constexpr std::size_t kRandomBytes = 32;
constexpr std::size_t kMinLength = 16, kMaxLength = 256;

Result<std::string> random_token() {
  std::uint8_t bytes[kRandomBytes];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = ::getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno_status("getrandom", "the control page's token");
    }
    got += static_cast<std::size_t>(n);
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (const std::uint8_t b : bytes) {
    out += kHex[b >> 4];
    out += kHex[b & 15];
  }
  return out;
}

}  // namespace

Result<std::string> load_or_create_token(const std::string& path, bool& created) {
  created = false;
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno != ENOENT) return errno_status("stat", path);
    auto token = random_token();
    if (!token) return token.status();
    if (Status s = write_file_atomic(path, *token + "\n", 0600); !s) {
      s.prefix("the control page's token: ");
      return s;
    }
    created = true;
    return token;
  }
  if (!S_ISREG(st.st_mode))
    return Status::error(ErrorCode::invalid_argument, "%s: the control page's token file is not a regular file",
                         path.c_str());
  if ((st.st_mode & 077) != 0)
    return Status::error(ErrorCode::invalid_argument,
                         "%s: the control page's token file can be read by others (mode %04o); run chmod 600 on it",
                         path.c_str(), static_cast<unsigned>(st.st_mode & 07777));
  auto text = read_file(path, 4096);
  if (!text) return text.status();
  std::string token = *text;
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r')) token.pop_back();
  bool printable = true;
  for (const char c : token) printable = printable && c > ' ' && c < 0x7f;
  if (token.size() < kMinLength || token.size() > kMaxLength || !printable)
    return Status::error(ErrorCode::parse_error,
                         "%s: the control page's token must be one line of %zu to %zu printable characters without "
                         "spaces (delete the file to have a new one made)",
                         path.c_str(), kMinLength, kMaxLength);
  return token;
}

bool tokens_equal(std::string_view given, std::string_view expected) noexcept {
  // Every byte of `expected` is compared whatever `given` holds; the lengths
  // differ only for a wrong token, which the difference then makes unequal.
  unsigned difference = given.size() == expected.size() ? 0u : 1u;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto g = static_cast<unsigned char>(i < given.size() ? given[i] : 0);
    difference |= g ^ static_cast<unsigned char>(expected[i]);
  }
  return difference == 0;
}

std::string_view bearer_token(std::string_view authorization) noexcept {
  constexpr std::string_view kScheme = "Bearer ";
  if (authorization.size() <= kScheme.size()) return {};
  for (std::size_t i = 0; i < kScheme.size(); ++i) {
    const char a = authorization[i], b = kScheme[i];
    if ((a | 0x20) != (b | 0x20)) return {};  // the scheme is case-insensitive (RFC 7235)
  }
  std::string_view t = authorization.substr(kScheme.size());
  while (!t.empty() && t.front() == ' ') t.remove_prefix(1);
  while (!t.empty() && t.back() == ' ') t.remove_suffix(1);
  return t;
}

}  // namespace fabmark::control
