// SPDX-License-Identifier: MIT
#include "platform/atomic_file.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <string>
#include <thread>

#include "platform/file_kind.hpp"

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
  EXPECT_EQ(s.message(), "/nonexistent-dir/x.bin: the folder /nonexistent-dir does not exist");
  EXPECT_EQ(s.code(), ErrorCode::not_found);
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

// A folder of its own per test, removed with its contents.
class Scratch {
 public:
  explicit Scratch(const std::string& name)
      : dir_(std::filesystem::temp_directory_path() / ("fabmark_af_" + name + std::to_string(::getpid()))) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  [[nodiscard]] std::string path(const std::string& name) const { return (dir_ / name).string(); }
  [[nodiscard]] int entries() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir_)) ++n;
    return n;
  }

 private:
  std::filesystem::path dir_;
};

// Runs read_file on a FIFO with a deadline. Should the read block (the bug this
// guards against), a writer opens and closes the FIFO at the deadline, which ends
// the read with EOF, and the test fails instead of hanging.
TEST(AtomicFile, ReadRefusesAFifoWithoutBlocking) {
  const Scratch scratch("fifo");
  const std::string fifo = scratch.path("in.yaml");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto reading = std::async(std::launch::async, [&] { return read_file(fifo).status(); });
  const bool in_time = reading.wait_for(std::chrono::seconds(5)) == std::future_status::ready;
  if (!in_time) {
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
  }
  const Status s = reading.get();
  EXPECT_TRUE(in_time) << "read_file blocked on a FIFO";
  EXPECT_EQ(s.code(), ErrorCode::invalid_argument);
  EXPECT_EQ(s.message(), fifo + ": is a FIFO; fabmark reads only regular files");
}

TEST(AtomicFile, ReadRefusesADirectoryAndStatesTheSizeLimit) {
  const Scratch scratch("dir");
  EXPECT_EQ(read_file("/tmp").status().message(), "/tmp: is a directory; fabmark reads only regular files");
  const std::string big = scratch.path("big.bin");
  ASSERT_TRUE(write_file_atomic(big, std::string(1000, 'a')).is_ok());
  EXPECT_EQ(read_file(big, 999).status().message(), big + ": file is 1000 bytes; the limit for this file is 999 bytes");
}

TEST(AtomicFile, WriteRefusesADeviceNodeAndAFifo) {
  const Status dev = write_file_atomic("/dev/null", std::string_view("x"));
  EXPECT_EQ(dev.code(), ErrorCode::invalid_argument);
  EXPECT_EQ(dev.message(), "/dev/null: is a character device; fabmark replaces only regular files");
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));  // still the device
  const Scratch scratch("wfifo");
  const std::string fifo = scratch.path("out.ply");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(write_file_atomic(fifo, std::string_view("x")).message(),
            fifo + ": is a FIFO; fabmark replaces only regular files");
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(scratch.entries(), 1);  // no temporary file left
}

TEST(AtomicFile, WriteGoesThroughASymlinkAndKeepsIt) {
  const Scratch scratch("link");
  const std::string target = scratch.path("target.yaml");
  const std::string link = scratch.path("link.yaml");
  ASSERT_TRUE(write_file_atomic(target, std::string_view("old")).is_ok());
  std::filesystem::create_symlink(target, link);
  ASSERT_TRUE(write_file_atomic(link, std::string_view("new")).is_ok());
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  EXPECT_EQ(*read_file(target), "new");
  EXPECT_EQ(*read_file(link), "new");
  EXPECT_EQ(scratch.entries(), 2);
}

TEST(AtomicFile, WriteRefusesADanglingSymlink) {
  const Scratch scratch("dangling");
  const std::string link = scratch.path("link.yaml");
  std::filesystem::create_symlink(scratch.path("missing.yaml"), link);
  const Status s = write_file_atomic(link, std::string_view("x"));
  EXPECT_EQ(s.message(), link +
                             ": a symbolic link whose target cannot be resolved (No such file or directory); fabmark "
                             "writes through a link only to an existing file");
  EXPECT_TRUE(std::filesystem::is_symlink(link));
}

TEST(AtomicFile, StaleTemporaryFilesOfAKilledWriteAreRemovedAtTheNextWrite) {
  const Scratch scratch("stale");
  const std::string path = scratch.path("summary.txt");
  const std::string stale = path + ".tmp.Ab3xYz";  // as mkstemp names them
  const std::string fresh = path + ".tmp.Q1w2E3";  // a write still running elsewhere
  const std::string other = scratch.path("other.txt.tmp.Ab3xYz");
  for (const auto& p : {stale, fresh, other}) ASSERT_TRUE(write_file_atomic(p, std::string_view("half")).is_ok());
  const timespec an_hour_ago[2] = {{::time(nullptr) - 3600, 0}, {::time(nullptr) - 3600, 0}};
  ASSERT_EQ(::utimensat(AT_FDCWD, stale.c_str(), an_hour_ago, 0), 0);
  ASSERT_EQ(::utimensat(AT_FDCWD, other.c_str(), an_hour_ago, 0), 0);
  ASSERT_TRUE(write_file_atomic(path, std::string_view("whole")).is_ok());
  EXPECT_FALSE(std::filesystem::exists(stale));
  EXPECT_TRUE(std::filesystem::exists(fresh));
  EXPECT_TRUE(std::filesystem::exists(other));  // another file's, left alone
  EXPECT_EQ(*read_file(path), "whole");
}

TEST(FileKind, ReportFolderMustBeEmptyUnlessReplacing) {
  const Scratch scratch("report");
  const std::string dir = scratch.path("run");
  ASSERT_TRUE(prepare_report_folder(dir, false).is_ok());  // created
  ASSERT_TRUE(prepare_report_folder(dir, false).is_ok());  // exists, empty
  ASSERT_TRUE(write_file_atomic(dir + "/summary.txt", std::string_view("earlier run")).is_ok());
  const Status s = prepare_report_folder(dir, false);
  EXPECT_EQ(s.code(), ErrorCode::invalid_argument);
  EXPECT_EQ(s.message(), dir +
                             ": the report folder exists and is not empty (it holds summary.txt); give --force to "
                             "replace its files, or name a new folder");
  EXPECT_TRUE(prepare_report_folder(dir, true).is_ok());
  EXPECT_EQ(prepare_report_folder(dir + "/summary.txt", true).message(),
            dir + "/summary.txt: is a regular file, not a report folder");
  EXPECT_EQ(prepare_report_folder(scratch.path("no/such"), false).message(),
            scratch.path("no/such") + ": cannot create the report folder: No such file or directory");
}

TEST(FileKind, OutputFileCheckedBeforeTheWork) {
  const Scratch scratch("check");
  EXPECT_TRUE(check_output_file(scratch.path("new.ply")).is_ok());
  EXPECT_EQ(check_output_file("/dev/null").message(),
            "/dev/null: is a character device; fabmark replaces only regular files");
  EXPECT_EQ(check_output_file(scratch.path("no/such/x.ply")).message(),
            scratch.path("no/such/x.ply") + ": the folder " + scratch.path("no/such") + " does not exist");
  if (::geteuid() != 0) {  // root writes anywhere
    const std::string ro = scratch.path("ro");
    std::filesystem::create_directories(ro);
    ASSERT_EQ(::chmod(ro.c_str(), 0555), 0);
    EXPECT_EQ(check_output_file(ro + "/x.ply").message(),
              ro + "/x.ply: the folder " + ro + " is not writable: Permission denied");
    ASSERT_EQ(::chmod(ro.c_str(), 0755), 0);
  }
}

}  // namespace
}  // namespace fabmark
