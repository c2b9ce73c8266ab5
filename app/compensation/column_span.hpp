// SPDX-License-Identifier: MIT
// Columns [x0, x1) of one projector row: where a step has to compute (the hull of
// the row's surface pixels), or what it lit. Empty when x0 >= x1.
#pragma once

namespace fabmark::compensation {

struct ColumnSpan {
  int x0 = 0, x1 = 0;
  [[nodiscard]] bool empty() const noexcept { return x0 >= x1; }
};

}  // namespace fabmark::compensation
