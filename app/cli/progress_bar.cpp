// SPDX-License-Identifier: MIT
#include "app/cli/progress_bar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <utility>

namespace fabmark::cli {

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), terminal_(isatty(STDERR_FILENO) == 1), start_(std::chrono::steady_clock::now()) {}

void ProgressBar::update(double done, double total, const std::string& text) {
  const auto now = std::chrono::steady_clock::now();
  const double fraction = total > 0 ? std::min(1.0, std::max(0.0, done / total)) : 1.0;
  const int percent = static_cast<int>(100 * fraction);
  if (terminal_) {
    if (now - last_ < std::chrono::milliseconds(100) && done < total) return;
  } else if (percent / 5 == last_percent_ / 5 && done < total) {
    return;
  }
  last_ = now;
  last_percent_ = percent;
  constexpr int kWidth = 24;
  char bar[kWidth + 1];
  const int filled = static_cast<int>(kWidth * fraction);
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
  bar[kWidth] = '\0';
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double left = fraction > 0.001 ? elapsed * (1 - fraction) / fraction : 0;
  std::fprintf(stderr, "%s%s [%s] %3d%%  %s  %.0fs left  ", terminal_ ? "\r" : "", label_.c_str(), bar, percent,
               text.c_str(), left);
  if (!terminal_) std::fputc('\n', stderr);
  std::fflush(stderr);
}

void ProgressBar::finish(const std::string& text) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s%s done in %.1f s  %s%s\n", terminal_ ? "\r" : "", label_.c_str(), elapsed, text.c_str(),
               terminal_ ? "                    " : "");
}

}  // namespace fabmark::cli
