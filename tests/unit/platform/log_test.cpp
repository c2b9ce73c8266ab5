// SPDX-License-Identifier: MIT
#include "platform/log.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <thread>
#include <vector>

namespace fabmark {
namespace {

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

TEST(Log, RecordsAreWrittenOnDrainInOrder) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  Log log(f, LogLevel::info);
  log.write(LogLevel::info, "frame %d late by %.1f ms", 17, 2.5);
  log.write(LogLevel::debug, "below the threshold");
  log.write(LogLevel::error, "camera %s lost", "ir_left");
  EXPECT_EQ(log.drain(), 2u);
  const std::string out = read_all(f);
  EXPECT_NE(out.find("info: frame 17 late by 2.5 ms"), std::string::npos);
  EXPECT_NE(out.find("error: camera ir_left lost"), std::string::npos);
  EXPECT_EQ(out.find("below the threshold"), std::string::npos);
  EXPECT_LT(out.find("frame 17"), out.find("ir_left"));
  std::fclose(f);
}

TEST(Log, FullQueueDropsAndCountsInsteadOfBlocking) {
  Log log(nullptr);
  for (std::size_t i = 0; i < Log::kCapacity + 10; ++i) log.write(LogLevel::info, "record %zu", i);
  EXPECT_EQ(log.dropped(), 10u);
  EXPECT_EQ(log.drain(), Log::kCapacity);
  log.write(LogLevel::info, "after drain");
  EXPECT_EQ(log.drain(), 1u);
}

TEST(Log, ManyProducersLoseNothingWhenDrained) {
  Log log(nullptr);
  constexpr int kThreads = 4, kEach = 50;  // 200 < capacity: nothing may drop
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&log, t] {
      for (int i = 0; i < kEach; ++i) log.write(LogLevel::info, "t%d i%d", t, i);
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(log.dropped(), 0u);
  EXPECT_EQ(log.drain(), static_cast<std::size_t>(kThreads * kEach));
}

}  // namespace
}  // namespace fabmark
