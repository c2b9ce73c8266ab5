// SPDX-License-Identifier: MIT
#include "platform/status.hpp"

#include <gtest/gtest.h>

#include <string>
#include <type_traits>

namespace fabmark {
namespace {

TEST(Status, OkByDefaultAndErrorCarriesCodeAndMessage) {
  EXPECT_TRUE(Status::ok().is_ok());
  const Status s = Status::error(ErrorCode::parse_error, "%s: field '%s': expected %d numbers", "rig.yaml", "K", 9);
  EXPECT_FALSE(s.is_ok());
  EXPECT_EQ(s.code(), ErrorCode::parse_error);
  EXPECT_EQ(s.message(), "rig.yaml: field 'K': expected 9 numbers");
}

TEST(Status, IsTriviallyCopyableSoTheRealTimePathNeverAllocates) { EXPECT_TRUE(std::is_trivially_copyable_v<Status>); }

TEST(Status, LongMessagesAreTruncatedVisibly) {
  const std::string long_text(1000, 'x');
  const Status s = Status::error(ErrorCode::io_error, "%s", long_text.c_str());
  EXPECT_EQ(s.message().size(), Status::kMessageCapacity - 1);
  EXPECT_EQ(s.message().substr(s.message().size() - 3), "...");
}

TEST(Status, PrefixAddsContextAndKeepsCode) {
  Status s = Status::error(ErrorCode::not_found, "no such key");
  s.prefix("%s: ", "layout.yaml");
  EXPECT_EQ(s.message(), "layout.yaml: no such key");
  EXPECT_EQ(s.code(), ErrorCode::not_found);
}

TEST(Result, HoldsValueOrStatus) {
  Result<int> good = 42;
  ASSERT_TRUE(good.is_ok());
  EXPECT_EQ(*good, 42);
  Result<int> bad = Status::error(ErrorCode::timeout, "camera: no frame within 20 ms");
  ASSERT_FALSE(bad.is_ok());
  EXPECT_EQ(bad.status().code(), ErrorCode::timeout);
  // An ok Status cannot pretend to be a value.
  Result<int> misuse = Status::ok();
  EXPECT_FALSE(misuse.is_ok());
  EXPECT_EQ(misuse.status().code(), ErrorCode::internal);
}

}  // namespace
}  // namespace fabmark
