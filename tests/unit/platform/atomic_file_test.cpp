// SPDX-License-Identifier: MIT
#include "platform/atomic_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace fabmark {
namespace {

TEST(AtomicFile, WritesExactBytesAndReplacesOldContent) {
  const auto dir = std::filesystem::temp_directory_path() / ("fabmark_af_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "out.bin").string();
  ASSERT_TRUE(write_file_atomic(path, std::string_view("first version")).is_ok());
  ASSERT_TRUE(write_file_atomic(path, std::string_view("second")).is_ok());
  auto back = read_file(path);
  ASSERT_TRUE(back.is_ok());
  EXPECT_EQ(*back, "second");
  // No temporary files are left beside it.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

TEST(AtomicFile, FailureLeavesNoFileAndSaysWhy) {
  const Status s = write_file_atomic("/nonexistent-dir/x.bin", std::string_view("data"));
  EXPECT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("/nonexistent-dir/x.bin"), std::string_view::npos);
  auto r = read_file("/nonexistent-dir/x.bin");
  EXPECT_EQ(r.status().code(), ErrorCode::not_found);
}

TEST(AtomicFile, ReadRefusesFilesOverTheLimit) {
  const std::string path = (std::filesystem::temp_directory_path() / "fabmark_af_big.bin").string();
  ASSERT_TRUE(write_file_atomic(path, std::string(1000, 'a')).is_ok());
  auto r = read_file(path, 999);
  EXPECT_EQ(r.status().code(), ErrorCode::out_of_range);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace fabmark
