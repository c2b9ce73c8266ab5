// SPDX-License-Identifier: MIT
// Runs the fabmark binary as a user would (FABMARK_BIN, set by the test's CMake
// target) and keeps its exit status and everything it printed, for the command
// line tests.
#pragma once

#include <sys/wait.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace fabmark::testing {

struct CommandRun {
  int status = -1;  // exit status; -1 if it did not exit normally
  std::string out;  // stdout and stderr
};

// `args` is appended to `program` and run by the shell.
inline CommandRun run_fabmark_as(const std::string& program, const std::string& args, bool with_stderr = true) {
  CommandRun r;
  const std::string command = program + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), p)) > 0) r.out.append(buffer.data(), n);
  const int status = pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// `args` is appended to the binary's path and run by the shell.
inline CommandRun run_fabmark(const std::string& args, bool with_stderr = true) {
  return run_fabmark_as(FABMARK_BIN, args, with_stderr);
}

// The same, killed after `seconds` by timeout(1) (exit 124, or 137 if it ignores
// SIGTERM): a command that blocks fails its test instead of hanging it.
inline CommandRun run_fabmark_within(int seconds, const std::string& args) {
  return run_fabmark_as("timeout -k 2 " + std::to_string(seconds) + " " + std::string(FABMARK_BIN), args);
}

// A fresh folder under the system's temporary directory for one test's files,
// named by `prefix` and the process id, and removed with everything in it.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix)
      : dir_(std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] const std::filesystem::path& dir() const noexcept { return dir_; }
  [[nodiscard]] std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  std::filesystem::path dir_;
};

}  // namespace fabmark::testing
