// SPDX-License-Identifier: MIT
#include "platform/child_deadline.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>

namespace fabmark {
namespace {

// Reaps `pid` if it has ended: 1 when it has, 0 when it still runs, -1 on error.
// ECHILD counts as ended: with SIGCHLD ignored the kernel reaps children itself.
int reap(pid_t pid, bool block) {
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, block ? 0 : WNOHANG);
    if (r == pid) return 1;
    if (r == 0) return 0;
    if (errno == EINTR) continue;
    return errno == ECHILD ? 1 : -1;
  }
}

void sleep_for(std::chrono::microseconds us) {
  timespec t{static_cast<time_t>(us.count() / 1000000), static_cast<long>(us.count() % 1000000) * 1000};
  while (nanosleep(&t, &t) != 0 && errno == EINTR) {
  }
}

}  // namespace

Result<ChildOutcome> run_in_child_within(std::chrono::milliseconds deadline, void (*work)(const void*),
                                         const void* arg) {
  const pid_t pid = fork();
  if (pid < 0) {
    return Status::error(errno == EAGAIN ? ErrorCode::busy : ErrorCode::io_error,
                         "fork (for a deadline on a library call): %s", std::strerror(errno));
  }
  if (pid == 0) {
    try {
      work(arg);
    } catch (...) {  // the parent runs `work` again and sees the exception itself
    }
    _exit(0);
  }
  // Poll with a growing pause: a small file parses in well under a millisecond, so
  // the first checks come quickly; a long wait costs a wake-up every 20 ms at most.
  const auto end = std::chrono::steady_clock::now() + deadline;
  std::chrono::microseconds pause{50};
  for (;;) {
    const int ended = reap(pid, false);
    if (ended < 0) return Status::error(ErrorCode::io_error, "waitpid: %s", std::strerror(errno));
    if (ended > 0) return ChildOutcome::returned;
    if (std::chrono::steady_clock::now() >= end) break;
    sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds{20000});
  }
  if (kill(pid, SIGKILL) != 0 && errno != ESRCH) {
    return Status::error(ErrorCode::io_error, "kill (a child past its deadline): %s", std::strerror(errno));
  }
  if (reap(pid, true) < 0) return Status::error(ErrorCode::io_error, "waitpid: %s", std::strerror(errno));
  return ChildOutcome::timed_out;
}

}  // namespace fabmark
