// SPDX-License-Identifier: MIT
// Scoring projected cross-hairs against where they belong (hil_crosshairs, and its
// host test in tests/unit/cli): for each expected position, the cross-hair in a
// window around it is found as the column and the row with the most lit pixels
// (its two arms' centre lines) and its distance to the expected position taken.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace fabmark::hil {

struct CrosshairScore {
  int scored = 0;
  int missing = 0;  // no lit pixel within the window
  int crowded = 0;  // another expected cross-hair within two windows: not scored
  double mean_px = -1;
  double worst_px = 0;
  std::vector<std::string> lines;  // one per marker scored or missing
};

// `lit(x, y)`: whether that pixel of the width x height image is lit. `where`:
// the expected centres (projector pixels), `ids` their marker numbers. `arm`:
// the cross-hair's arm length (CrosshairStage's default 12).
inline CrosshairScore score_crosshairs(const std::function<bool(int, int)>& lit, int width, int height,
                                       const std::vector<Eigen::Vector2d>& where, const std::vector<int>& ids,
                                       int arm = 12) {
  CrosshairScore out;
  const int reach = arm + 3;
  double sum = 0;
  for (std::size_t k = 0; k < where.size(); ++k) {
    const Eigen::Vector2d p = where[k];
    const int x0 = static_cast<int>(std::lround(p.x())), y0 = static_cast<int>(std::lround(p.y()));
    if (x0 - reach < 0 || y0 - reach < 0 || x0 + reach >= width || y0 + reach >= height) continue;
    bool alone = true;
    for (std::size_t j = 0; j < where.size(); ++j)
      if (j != k && (where[j] - p).cwiseAbs().maxCoeff() < 2 * reach) alone = false;
    if (!alone) {
      ++out.crowded;
      continue;
    }
    std::vector<int> column(2 * reach + 1, 0), row(2 * reach + 1, 0);
    int count = 0;
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx)
        if (lit(x0 + dx, y0 + dy)) {
          ++column[dx + reach];
          ++row[dy + reach];
          ++count;
        }
    char line[160];
    if (count == 0) {
      ++out.missing;
      std::snprintf(line, sizeof line, "marker %2d: no cross-hair within %d px of (%.1f, %.1f)", ids[k], reach, p.x(),
                    p.y());
      out.lines.emplace_back(line);
      continue;
    }
    const auto cx = std::max_element(column.begin(), column.end()) - column.begin();
    const auto cy = std::max_element(row.begin(), row.end()) - row.begin();
    const Eigen::Vector2d found(static_cast<double>(x0 + cx - reach), static_cast<double>(y0 + cy - reach));
    const double d = (found - p).norm();
    std::snprintf(line, sizeof line, "marker %2d: belongs at (%7.2f, %7.2f), drawn at (%4.0f, %4.0f): %.2f px", ids[k],
                  p.x(), p.y(), found.x(), found.y(), d);
    out.lines.emplace_back(line);
    sum += d;
    out.worst_px = std::max(out.worst_px, d);
    ++out.scored;
  }
  if (out.scored > 0) out.mean_px = sum / out.scored;
  return out;
}

}  // namespace fabmark::hil
