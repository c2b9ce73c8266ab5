// SPDX-License-Identifier: MIT
#include "app/control/control_token.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <string>

#include "platform/atomic_file.hpp"

namespace fabmark::control {
namespace {

std::string fresh_dir() {
  std::string d = ::testing::TempDir() + "control_token_XXXXXX";
  return mkdtemp(d.data());
}

TEST(ControlToken, MadeOnceWithMode0600ThenReadBack) {
  const std::string path = fresh_dir() + "/token";
  bool created = false;
  auto first = load_or_create_token(path, created);
  ASSERT_TRUE(first) << first.status().c_str();
  EXPECT_TRUE(created);
  // 256 random bits as hex.
  ASSERT_EQ(first->size(), 64u);
  EXPECT_EQ(first->find_first_not_of("0123456789abcdef"), std::string::npos);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  auto again = load_or_create_token(path, created);
  ASSERT_TRUE(again);
  EXPECT_FALSE(created);
  EXPECT_EQ(*again, *first);
  // Another file, another token: the generator is not a constant.
  auto other = load_or_create_token(fresh_dir() + "/token", created);
  ASSERT_TRUE(other);
  EXPECT_NE(*other, *first);
}

TEST(ControlToken, AFileOthersCanReadOrABadOneIsRefusedWithWhatToDo) {
  const std::string dir = fresh_dir();
  bool created = false;
  ASSERT_TRUE(write_file_atomic(dir + "/open", std::string_view("0123456789abcdef0123\n"), 0644));
  auto open = load_or_create_token(dir + "/open", created);
  ASSERT_FALSE(open);
  EXPECT_NE(std::string(open.status().c_str()).find("run chmod 600"), std::string::npos) << open.status().c_str();
  ASSERT_TRUE(write_file_atomic(dir + "/short", std::string_view("abc\n"), 0600));
  auto short_one = load_or_create_token(dir + "/short", created);
  ASSERT_FALSE(short_one);
  EXPECT_NE(std::string(short_one.status().c_str()).find("16 to 256 printable"), std::string::npos);
  ASSERT_EQ(::mkdir((dir + "/folder").c_str(), 0700), 0);
  EXPECT_FALSE(load_or_create_token(dir + "/folder", created));
}

TEST(ControlToken, ComparedWholeAndTakenFromTheBearerHeader) {
  EXPECT_TRUE(tokens_equal("secret-token-123", "secret-token-123"));
  EXPECT_FALSE(tokens_equal("secret-token-124", "secret-token-123"));
  EXPECT_FALSE(tokens_equal("secret-token-12", "secret-token-123"));
  EXPECT_FALSE(tokens_equal("secret-token-1234", "secret-token-123"));
  EXPECT_FALSE(tokens_equal("", "secret-token-123"));
  EXPECT_EQ(bearer_token("Bearer abc"), "abc");
  EXPECT_EQ(bearer_token("bearer  abc "), "abc");
  EXPECT_EQ(bearer_token("Basic abc"), "");
  EXPECT_EQ(bearer_token("Bearer "), "");
  EXPECT_EQ(bearer_token(""), "");
}

}  // namespace
}  // namespace fabmark::control
