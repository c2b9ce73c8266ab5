// SPDX-License-Identifier: MIT
#include "app/calibration/chessboard_checks.hpp"

#include <algorithm>
#include <cmath>

namespace fabmark::calibration {
namespace {

// Probes sit 0.15 of a square along each axis from the point: inside even the
// narrow edge squares many boards have (a fifth of a square or more), and at
// least 1.5 px away so that blur across the edges does not mix the colours.
constexpr double kProbe = 0.15;
constexpr double kMinProbePx = 1.5;
// Fraction of the grid's own saddle contrast a point needs to count as one.
constexpr double kSaddleFraction = 0.3;
// Fraction of a side's continuation points that must be saddles.
constexpr double kContinuesFraction = 0.6;

bool bilinear(const cv::Mat& grey, const Eigen::Vector2d& p, double& out) {
  const double x = p.x(), y = p.y();
  if (!(x >= 0 && y >= 0 && x < grey.cols - 1 && y < grey.rows - 1)) return false;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](int r, int c) { return static_cast<double>(grey.at<unsigned char>(r, c)); };
  out = (1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)) +
        fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1));
  return true;
}

// Separation of the two diagonal pairs (positive for a saddle of either
// phase); NaN when a probe falls outside the image.
double saddle_separation(const cv::Mat& grey, const Eigen::Vector2d& p, Eigen::Vector2d a, Eigen::Vector2d b) {
  const auto scaled = [](Eigen::Vector2d v) {
    const double n = v.norm();
    return n * kProbe < kMinProbePx && n > 0 ? Eigen::Vector2d(v * (kMinProbePx / n)) : Eigen::Vector2d(v * kProbe);
  };
  a = scaled(a);
  b = scaled(b);
  double pp, mm, pm, mp;
  if (!bilinear(grey, p + a + b, pp) || !bilinear(grey, p - a - b, mm) || !bilinear(grey, p + a - b, pm) ||
      !bilinear(grey, p - a + b, mp)) {
    return NAN;
  }
  const double s1 = std::min(pp, mm) - std::max(pm, mp);
  const double s2 = std::min(pm, mp) - std::max(pp, mm);
  return std::max(s1, s2);
}

struct Grid {
  const std::vector<Eigen::Vector2d>& c;
  BoardSize size;
  [[nodiscard]] const Eigen::Vector2d& at(int i, int j) const { return c[j * size.columns + i]; }
  // Step to the next corner along i (j), one-sided at the grid's edge.
  [[nodiscard]] Eigen::Vector2d step_i(int i, int j) const {
    return i + 1 < size.columns ? Eigen::Vector2d(at(i + 1, j) - at(i, j)) : Eigen::Vector2d(at(i, j) - at(i - 1, j));
  }
  [[nodiscard]] Eigen::Vector2d step_j(int i, int j) const {
    return j + 1 < size.rows ? Eigen::Vector2d(at(i, j + 1) - at(i, j)) : Eigen::Vector2d(at(i, j) - at(i, j - 1));
  }
};

// The median separation of the grid's own corners: what a saddle looks like
// in this image (its contrast, blur and lighting).
double typical_separation(const cv::Mat& grey, const Grid& g) {
  std::vector<double> s;
  for (int j = 0; j < g.size.rows; ++j) {
    for (int i = 0; i < g.size.columns; ++i) {
      const double v = saddle_separation(grey, g.at(i, j), g.step_i(i, j), g.step_j(i, j));
      if (std::isfinite(v)) s.push_back(v);
    }
  }
  if (s.empty()) return 0;
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  return s[s.size() / 2];
}

struct Levels {
  double dark = 0, light = 0;
};

// Median grey of the two colours of the grid's inner squares, sampled at
// their centres (the mean of their four corners).
Levels square_levels(const cv::Mat& grey, const Grid& g) {
  std::vector<double> even, odd;
  for (int j = 0; j + 1 < g.size.rows; ++j) {
    for (int i = 0; i + 1 < g.size.columns; ++i) {
      const Eigen::Vector2d c = (g.at(i, j) + g.at(i + 1, j) + g.at(i, j + 1) + g.at(i + 1, j + 1)) / 4;
      double v;
      if (bilinear(grey, c, v)) ((i + j) % 2 == 0 ? even : odd).push_back(v);
    }
  }
  const auto median = [](std::vector<double>& a) -> double {
    if (a.empty()) return NAN;
    std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
    return a[a.size() / 2];
  };
  const double e = median(even), o = median(odd);
  return {std::min(e, o), std::max(e, o)};
}

// Mean grey along the two outer diagonals of an edge point, from a tenth to
// a fifth of a square out (at least 2 px, clear of the blur of the edges):
// reaches into a narrow edge square, stays short of what lies beyond.
std::pair<double, double> outer_diagonals(const cv::Mat& grey, const Eigen::Vector2d& p, const Eigen::Vector2d& out,
                                          const Eigen::Vector2d& along) {
  double sum[2] = {0, 0};
  int n[2] = {0, 0};
  const double start = std::max(0.1, 2.0 / std::max(out.norm(), 1e-9));
  for (double t = start; t <= 0.2 + 1e-9; t += 0.025) {
    for (int k = 0; k < 2; ++k) {
      double v;
      if (bilinear(grey, p + t * (out + (k ? 1.0 : -1.0) * along), v)) {
        sum[k] += v;
        ++n[k];
      }
    }
  }
  return {n[0] ? sum[0] / n[0] : NAN, n[1] ? sum[1] / n[1] : NAN};
}

}  // namespace

bool filled_corners_are_plausible(const cv::Mat& grey, const std::vector<Eigen::Vector2d>& corners,
                                  const std::vector<bool>& filled, BoardSize size) {
  const int w = size.columns, h = size.rows;
  const Grid g{corners, size};
  const double typical = typical_separation(grey, g);
  const Levels levels = square_levels(grey, g);
  if (!(typical > 0) || !(levels.light > levels.dark)) return false;
  const double mid = (levels.dark + levels.light) / 2;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      if (!filled[j * w + i]) continue;
      const Eigen::Vector2d& p = g.at(i, j);
      if (i > 0 && i + 1 < w && j > 0 && j + 1 < h) {
        const double v = saddle_separation(grey, p, g.step_i(i, j), g.step_j(i, j));
        if (!(v > kSaddleFraction * typical)) return false;
        continue;
      }
      // On an edge line: beyond a true corner the two outer squares (perhaps
      // narrow) differ in colour; beyond the board's outline both are margin,
      // or both background. The grid's four corners are not probed: one of
      // their outer squares is the board's corner square, often a sliver.
      const bool grid_corner = (i == 0 || i == w - 1) && (j == 0 || j == h - 1);
      if (grid_corner) continue;
      std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> sides;  // outward, along
      if (j == 0) sides.emplace_back(g.at(i, 0) - g.at(i, 1), g.step_i(i, j));
      if (j == h - 1) sides.emplace_back(g.at(i, h - 1) - g.at(i, h - 2), g.step_i(i, j));
      if (i == 0) sides.emplace_back(g.at(0, j) - g.at(1, j), g.step_j(i, j));
      if (i == w - 1) sides.emplace_back(g.at(w - 1, j) - g.at(w - 2, j), g.step_j(i, j));
      for (const auto& [out, along] : sides) {
        const auto [a, b] = outer_diagonals(grey, p, out, along);
        if (!((a - mid) * (b - mid) < 0)) return false;
      }
    }
  }
  return true;
}

bool board_continues(const cv::Mat& grey, const std::vector<Eigen::Vector2d>& corners, BoardSize size) {
  const Grid g{corners, size};
  const double typical = typical_separation(grey, g);
  if (!(typical > 0)) return false;
  // Beyond a side: extrapolate each line of corners across it, quadratically
  // (3 p0 - 3 p1 + p2) so perspective's shrinking spacing is followed.
  const auto beyond = [](const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2) {
    return Eigen::Vector2d(3 * p0 - 3 * p1 + p2);
  };
  const auto side = [&](int count, auto point_and_axes) {
    int saddles = 0;
    for (int k = 0; k < count; ++k) {
      Eigen::Vector2d q, a, b;
      point_and_axes(k, q, a, b);
      const double v = saddle_separation(grey, q, a, b);
      if (v > kSaddleFraction * typical) ++saddles;
    }
    return saddles >= kContinuesFraction * count;
  };
  const int w = size.columns, h = size.rows;
  if (w < 3 || h < 3) return false;
  const bool top = side(w, [&](int i, Eigen::Vector2d& q, Eigen::Vector2d& a, Eigen::Vector2d& b) {
    q = beyond(g.at(i, 0), g.at(i, 1), g.at(i, 2));
    a = g.step_i(i, 0);
    b = g.at(i, 0) - g.at(i, 1);
  });
  const bool bottom = side(w, [&](int i, Eigen::Vector2d& q, Eigen::Vector2d& a, Eigen::Vector2d& b) {
    q = beyond(g.at(i, h - 1), g.at(i, h - 2), g.at(i, h - 3));
    a = g.step_i(i, h - 1);
    b = g.at(i, h - 1) - g.at(i, h - 2);
  });
  const bool left = side(h, [&](int j, Eigen::Vector2d& q, Eigen::Vector2d& a, Eigen::Vector2d& b) {
    q = beyond(g.at(0, j), g.at(1, j), g.at(2, j));
    a = g.at(0, j) - g.at(1, j);
    b = g.step_j(0, j);
  });
  const bool right = side(h, [&](int j, Eigen::Vector2d& q, Eigen::Vector2d& a, Eigen::Vector2d& b) {
    q = beyond(g.at(w - 1, j), g.at(w - 2, j), g.at(w - 3, j));
    a = g.at(w - 1, j) - g.at(w - 2, j);
    b = g.step_j(w - 1, j);
  });
  return top || bottom || left || right;
}

}  // namespace fabmark::calibration
