// SPDX-License-Identifier: MIT
#include "app/control/json_object.hpp"

#include <cmath>
#include <cstdlib>

namespace fabmark::control {

namespace {

// A byte the error message can show as it is (the reply is JSON, so UTF-8).
bool printable(char c) noexcept { return c >= 0x20 && c < 0x7f; }

class Reader {
 public:
  explicit Reader(std::string_view t) : t_(t) {}

  void skip_space() noexcept {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\t' || t_[i_] == '\n' || t_[i_] == '\r')) ++i_;
  }
  [[nodiscard]] bool at_end() const noexcept { return i_ >= t_.size(); }
  [[nodiscard]] char peek() const noexcept { return at_end() ? '\0' : t_[i_]; }
  bool eat(char c) noexcept {
    if (peek() != c) return false;
    ++i_;
    return true;
  }
  [[nodiscard]] Status expected(const char* what) const {
    if (at_end()) return Status::error(ErrorCode::parse_error, "JSON body: the text ends where %s was expected", what);
    return Status::error(ErrorCode::parse_error, "JSON body: %s expected at byte %zu, found '%c'", what, i_,
                         printable(t_[i_]) ? t_[i_] : '?');
  }

  // A string after its opening quote, UTF-8 kept as it is; \u escapes below 0x80
  // only (a key or a texture name never needs more).
  Result<std::string> string() {
    std::string out;
    while (!at_end()) {
      const char c = t_[i_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20)
        return Status::error(ErrorCode::parse_error, "JSON body: a control character inside a string at byte %zu",
                             i_ - 1);
      if (static_cast<unsigned char>(c) >= 0x80) {
        // RFC 8259 text is UTF-8: a multi-byte sequence is kept whole, anything
        // else refused (what is echoed back in a message must be UTF-8 too).
        const auto lead = static_cast<unsigned char>(c);
        const std::size_t n = lead >= 0xf0 && lead < 0xf5   ? 3
                              : lead >= 0xe0 && lead < 0xf0 ? 2
                              : lead >= 0xc2 && lead < 0xe0 ? 1
                                                            : 0;
        bool ok = n > 0 && t_.size() - i_ >= n;
        for (std::size_t k = 0; ok && k < n; ++k) ok = (static_cast<unsigned char>(t_[i_ + k]) & 0xc0) == 0x80;
        if (!ok)
          return Status::error(ErrorCode::parse_error, "JSON body: a string that is not UTF-8 at byte %zu", i_ - 1);
        out += c;
        out.append(t_.substr(i_, n));
        i_ += n;
        continue;
      }
      if (c != '\\') {
        out += c;
        continue;
      }
      if (at_end()) break;
      const char e = t_[i_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (t_.size() - i_ < 4) return expected("four hex digits after \\u");
          unsigned v = 0;
          for (int k = 0; k < 4; ++k) {
            const char h = t_[i_++];
            v <<= 4;
            if (h >= '0' && h <= '9')
              v |= static_cast<unsigned>(h - '0');
            else if (h >= 'a' && h <= 'f')
              v |= static_cast<unsigned>(h - 'a' + 10);
            else if (h >= 'A' && h <= 'F')
              v |= static_cast<unsigned>(h - 'A' + 10);
            else
              return Status::error(ErrorCode::parse_error, "JSON body: a bad \\u escape at byte %zu", i_ - 1);
          }
          if (v == 0 || v >= 0x80)
            return Status::error(ErrorCode::parse_error,
                                 "JSON body: \\u%04x at byte %zu: only escapes of ASCII characters are accepted", v,
                                 i_ - 6);
          out += static_cast<char>(v);
          break;
        }
        default:
          return Status::error(ErrorCode::parse_error, "JSON body: an unknown escape \\%c at byte %zu", e, i_ - 2);
      }
    }
    return Status::error(ErrorCode::parse_error, "JSON body: a string is not closed");
  }

  // RFC 8259's number grammar, checked before strtod reads it.
  Result<double> number() {
    const std::size_t start = i_;
    eat('-');
    if (eat('0')) {
    } else if (peek() >= '1' && peek() <= '9') {
      while (peek() >= '0' && peek() <= '9') ++i_;
    } else {
      return expected("a digit");
    }
    if (eat('.')) {
      if (!(peek() >= '0' && peek() <= '9')) return expected("a digit after the decimal point");
      while (peek() >= '0' && peek() <= '9') ++i_;
    }
    if (peek() == 'e' || peek() == 'E') {
      ++i_;
      if (!eat('+')) eat('-');
      if (!(peek() >= '0' && peek() <= '9')) return expected("a digit in the exponent");
      while (peek() >= '0' && peek() <= '9') ++i_;
    }
    const std::string text(t_.substr(start, i_ - start));
    const double v = std::strtod(text.c_str(), nullptr);
    if (!std::isfinite(v))
      return Status::error(ErrorCode::out_of_range, "JSON body: the number at byte %zu is too large", start);
    return v;
  }

  bool word(std::string_view w) noexcept {
    if (t_.substr(i_, w.size()) != w) return false;
    i_ += w.size();
    return true;
  }

 private:
  std::string_view t_;
  std::size_t i_ = 0;
};

}  // namespace

Result<JsonObject> JsonObject::parse(std::string_view text) {
  if (text.size() > kMaxBytes)
    return Status::error(ErrorCode::out_of_range, "JSON body: %zu bytes; a request body may have at most %zu",
                         text.size(), kMaxBytes);
  Reader r(text);
  r.skip_space();
  if (!r.eat('{')) return r.expected("a JSON object ('{')");
  JsonObject out;
  r.skip_space();
  if (!r.eat('}')) {
    for (;;) {
      r.skip_space();
      if (!r.eat('"')) return r.expected("a key in quotes");
      auto key = r.string();
      if (!key) return key.status();
      if (out.find(*key) != nullptr)
        return Status::error(ErrorCode::invalid_argument, "JSON body: the key \"%s\" is given twice", key->c_str());
      r.skip_space();
      if (!r.eat(':')) return r.expected("':' after a key");
      r.skip_space();
      JsonMember m{std::move(*key), false};
      const char c = r.peek();
      if (c == '"') {
        r.eat('"');
        auto s = r.string();
        if (!s) return s.status();
        m.value = std::move(*s);
      } else if (c == '-' || (c >= '0' && c <= '9')) {
        auto v = r.number();
        if (!v) return v.status();
        m.value = *v;
      } else if (r.word("true")) {
        m.value = true;
      } else if (r.word("false")) {
        m.value = false;
      } else if (c == '{' || c == '[' || c == 'n') {
        return Status::error(ErrorCode::invalid_argument,
                             "JSON body: \"%s\": objects, arrays and null are not accepted (a string, a number, "
                             "true or false)",
                             m.key.c_str());
      } else {
        return r.expected("a value");
      }
      out.members_.push_back(std::move(m));
      r.skip_space();
      if (r.eat('}')) break;
      if (!r.eat(',')) return r.expected("',' or '}'");
    }
  }
  r.skip_space();
  if (!r.at_end()) return r.expected("the end of the body");
  return out;
}

const JsonMember* JsonObject::find(std::string_view key) const noexcept {
  for (const JsonMember& m : members_)
    if (m.key == key) return &m;
  return nullptr;
}

const char* json_type_name(const JsonMember& m) noexcept {
  if (std::holds_alternative<std::string>(m.value)) return "a string";
  if (std::holds_alternative<double>(m.value)) return "a number";
  return "true or false";
}

}  // namespace fabmark::control
