// SPDX-License-Identifier: MIT
// A one-line progress bar on stderr for long commands: a bar, a fraction, the
// caller's text and the time left, redrawn at most ten times a second (and every
// time when stderr is not a terminal would flood a log, so then only every 5%).
#pragma once

#include <chrono>
#include <string>

namespace fabmark::cli {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  // `done` of `total`, with `text` after the bar.
  void update(double done, double total, const std::string& text);
  void finish(const std::string& text);

 private:
  std::string label_;
  bool terminal_ = false;
  std::chrono::steady_clock::time_point start_, last_;
  int last_percent_ = -1;
};

}  // namespace fabmark::cli
