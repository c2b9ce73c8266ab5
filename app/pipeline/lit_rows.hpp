// SPDX-License-Identifier: MIT
// Copying a projector frame whose light covers a small part of it. The object
// fills a few hundred of the 1280x800 projector's rows and a part of each, and
// the rest of the frame is black: copying all of it into a scan-out buffer or the
// pairing history costs a 3-4 MB pass per frame for nothing. Each destination
// remembers, per row, which columns it may hold light in; a copy then visits
// the hull of those and the source's lit columns (what it lit before becomes black,
// what is lit now is written) and nothing else.
#pragma once

#include <algorithm>
#include <span>
#include <vector>

#include "app/compensation/column_span.hpp"

namespace fabmark::pipeline {

class LitRows {
 public:
  LitRows() = default;
  // A destination whose content is unknown (fresh memory, a buffer the driver
  // handed over): every column of every row may hold anything, so the first copy
  // writes it whole.
  LitRows(int height, int width) : rows_(static_cast<std::size_t>(height), compensation::ColumnSpan{0, width}) {}

  // For each row of `now` (the source's lit columns), calls write(y, x0, x1) over
  // the hull of this destination's and the source's columns, then records the
  // source's. Rows past either's height are not visited.
  template <class Write>
  void copy(std::span<const compensation::ColumnSpan> now, int width, Write&& write) noexcept {
    const std::size_t n = std::min(rows_.size(), now.size());
    for (std::size_t y = 0; y < n; ++y) {
      const compensation::ColumnSpan before = rows_[y];
      const compensation::ColumnSpan after{std::max(now[y].x0, 0), std::min(now[y].x1, width)};
      compensation::ColumnSpan hull =
          before.empty()  ? after
          : after.empty() ? before
                          : compensation::ColumnSpan{std::min(before.x0, after.x0), std::max(before.x1, after.x1)};
      hull.x0 = std::max(hull.x0, 0);
      hull.x1 = std::min(hull.x1, width);
      if (!hull.empty()) write(static_cast<int>(y), hull.x0, hull.x1);
      rows_[y] = after.empty() ? compensation::ColumnSpan{} : after;
    }
  }
  [[nodiscard]] std::span<const compensation::ColumnSpan> rows() const noexcept { return rows_; }

 private:
  std::vector<compensation::ColumnSpan> rows_;
};

}  // namespace fabmark::pipeline
