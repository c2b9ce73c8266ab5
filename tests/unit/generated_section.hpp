// SPDX-License-Identifier: MIT
// A README section a schema generates: the text between the line `begin` and the
// marker `end` in the file at `path` (relative to the source tree). Tests compare
// it with the schema's table byte for byte.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "platform/atomic_file.hpp"
#include "platform/status.hpp"

namespace fabmark::testing {

inline Result<std::string> generated_section(const std::string& path, const std::string& begin,
                                             const std::string& end) {
  const auto text = read_file(std::string(FABMARK_TEST_DATA) + "/../../" + path, 1 << 20);
  if (!text) return text.status();
  const auto b = text->find(begin + "\n");
  if (b == std::string::npos) return Status::error(ErrorCode::not_found, "%s: no '%s'", path.c_str(), begin.c_str());
  const auto from = b + begin.size() + 1;
  const auto e = text->find(end, from);
  if (e == std::string::npos) return Status::error(ErrorCode::not_found, "%s: no '%s'", path.c_str(), end.c_str());
  return text->substr(from, e - from);
}

// The README `readme`'s table of the NAME keys (between "<!-- NAME keys: generated
// from SOURCE -->" and "<!-- end of NAME keys -->") is `table`, byte for byte; when
// it is not, the schema's table is printed to paste in.
inline void expect_generated_table(const std::string& readme, const std::string& name, const std::string& source,
                                   const std::string& table) {
  const auto section = generated_section(readme, "<!-- " + name + " keys: generated from " + source + " -->",
                                         "<!-- end of " + name + " keys -->");
  ASSERT_TRUE(section.is_ok()) << section.status().c_str();
  EXPECT_EQ(*section, table) << readme << "'s table differs from the schema; the schema's is:\n" << table;
}

}  // namespace fabmark::testing
