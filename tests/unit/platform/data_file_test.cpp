// SPDX-License-Identifier: MIT
// Where the shipped data is found: PREFIX/share/fabmark beside an installed
// PREFIX/bin program, the source tree's tests/data otherwise.
#include "platform/data_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace fabmark {
namespace {

// A PREFIX with bin/ and share/fabmark/bunny.ply, as the package lays it out.
class InstalledPrefix : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/fabmark-prefix-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    prefix_ = tmpl;
    ASSERT_EQ(mkdir((prefix_ + "/bin").c_str(), 0755), 0);
    ASSERT_EQ(mkdir((prefix_ + "/share").c_str(), 0755), 0);
    ASSERT_EQ(mkdir((prefix_ + "/share/fabmark").c_str(), 0755), 0);
    std::FILE* f = std::fopen((prefix_ + "/share/fabmark/bunny.ply").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("ply\n", f);
    std::fclose(f);
  }
  void TearDown() override {
    std::remove((prefix_ + "/share/fabmark/bunny.ply").c_str());
    rmdir((prefix_ + "/share/fabmark").c_str());
    rmdir((prefix_ + "/share").c_str());
    rmdir((prefix_ + "/bin").c_str());
    rmdir(prefix_.c_str());
  }
  std::string prefix_;
};

TEST_F(InstalledPrefix, AnInstalledProgramFindsTheFileUnderItsPrefix) {
  EXPECT_EQ(data_file_for(prefix_ + "/bin/fabmark", "bunny.ply"), prefix_ + "/share/fabmark/bunny.ply");
}

TEST_F(InstalledPrefix, AFileThePrefixLacksComesFromTheSourceTree) {
  EXPECT_EQ(data_file_for(prefix_ + "/bin/fabmark", "umeyama_example.json"),
            std::string(FABMARK_TEST_DATA) + "/umeyama_example.json");
}

TEST_F(InstalledPrefix, AProgramOutsideABinFolderUsesTheSourceTree) {
  // A build tree's program (build/default/app/cli/fabmark) is not PREFIX/bin/.
  EXPECT_EQ(data_file_for(prefix_ + "/share/fabmark", "bunny.ply"), std::string(FABMARK_TEST_DATA) + "/bunny.ply");
  EXPECT_EQ(data_file_for("", "bunny.ply"), std::string(FABMARK_TEST_DATA) + "/bunny.ply");
  EXPECT_EQ(data_file_for("fabmark", "bunny.ply"), std::string(FABMARK_TEST_DATA) + "/bunny.ply");
}

TEST(DataFile, ThisBuildTreesTestFindsTheBunnyItShips) {
  const std::string path = data_file("bunny.ply");
  EXPECT_EQ(path, std::string(FABMARK_TEST_DATA) + "/bunny.ply");
  EXPECT_EQ(access(path.c_str(), R_OK), 0) << path;
}

}  // namespace
}  // namespace fabmark
