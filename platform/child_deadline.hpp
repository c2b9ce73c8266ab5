// SPDX-License-Identifier: MIT
// Running a library call that may never return under a deadline. A thread stuck in
// a loop cannot be stopped; a forked copy of the process can. fabmark uses this to
// ask whether OpenCV 4.6's YAML parser finishes on a file before the process
// itself parses it (the parser loops for ever on some malformed text, found by the
// fuzzers), so a bad file is an error message, not a hung appliance.
#pragma once

#include <chrono>
#include <utility>

#include "platform/status.hpp"

namespace fabmark {

enum class ChildOutcome {
  returned,   // `work` returned (or threw, or the child died): the caller may run it itself
  timed_out,  // still running at the deadline; the child was killed
};

// Runs `work(arg)` in a child made by fork() and waits for it at most `deadline`.
// The child shares nothing back: it only tells whether the call ends. It exits
// with _exit, so no atexit handler or buffered stream of the parent runs twice.
// The parent's threads do not exist in the child, so `work` must not wait for them.
// Errors: fork or waitpid failing (io_error, busy when the process limit is hit).
Result<ChildOutcome> run_in_child_within(std::chrono::milliseconds deadline, void (*work)(const void*),
                                         const void* arg);

// The same for any callable: run_in_child_within(deadline, [&] { ... }).
template <typename Work>
Result<ChildOutcome> run_in_child_within(std::chrono::milliseconds deadline, const Work& work) {
  return run_in_child_within(
      deadline, [](const void* w) { (*static_cast<const Work*>(w))(); }, &work);
}

}  // namespace fabmark
