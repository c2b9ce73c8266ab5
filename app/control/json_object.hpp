// SPDX-License-Identifier: MIT
// The request bodies of the control page's API: one flat JSON object (RFC 8259)
// whose values are strings, numbers or true/false, as {"texture": "giraffe"} or
// {"specular": 0.4}. Nested objects, arrays and null are refused (no call takes
// them), as are repeated keys, trailing text and bodies over kMaxBytes; every
// refusal says where (the byte offset) and what was expected.
#pragma once

#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "platform/status.hpp"

namespace fabmark::control {

struct JsonMember {
  std::string key;
  std::variant<std::string, double, bool> value;
};

class JsonObject {
 public:
  static constexpr std::size_t kMaxBytes = 4096;
  static Result<JsonObject> parse(std::string_view text);

  [[nodiscard]] const std::vector<JsonMember>& members() const noexcept { return members_; }
  [[nodiscard]] const JsonMember* find(std::string_view key) const noexcept;

 private:
  std::vector<JsonMember> members_;
};

// "string", "number" or "true or false": for messages.
const char* json_type_name(const JsonMember& m) noexcept;

}  // namespace fabmark::control
