// SPDX-License-Identifier: MIT
#include "app/calibration/chessboard_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace fabmark::calibration {
namespace {

using Lattice = std::pair<int, int>;

// Corner offsets of a cell, clockwise on screen like the quad vertices.
constexpr std::array<Lattice, 4> kOffset = {{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};

struct Link {
  int quad = -1;
  int vertex = -1;
};

// Vertex links: mutual nearest vertices of two quads that sit diagonally to each
// other (each quad lies beyond the shared corner as seen from the other).
std::vector<std::array<Link, 4>> link_vertices(const std::vector<Quad>& quads) {
  const int n = static_cast<int>(quads.size());
  std::vector<std::array<Link, 4>> best(quads.size());
  std::vector<std::array<double, 4>> best_d(quads.size());
  for (auto& d : best_d) d.fill(std::numeric_limits<double>::infinity());
  for (int a = 0; a < n; ++a) {
    const Eigen::Vector2d ca = quads[a].centre();
    for (int b = a + 1; b < n; ++b) {
      const Eigen::Vector2d cb = quads[b].centre();
      const double limit = std::min(quads[a].shortest_side(), quads[b].shortest_side());
      if ((ca - cb).norm() > 4 * std::max(quads[a].shortest_side(), quads[b].shortest_side()) + limit) continue;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d& va = quads[a].vertices[k];
        for (int m = 0; m < 4; ++m) {
          const Eigen::Vector2d& vb = quads[b].vertices[m];
          const double d = (va - vb).norm();
          if (d > limit) continue;
          const Eigen::Vector2d mid = (va + vb) / 2;
          if ((mid - ca).dot(cb - mid) <= 0) continue;
          if (d < best_d[a][k]) {
            best_d[a][k] = d;
            best[a][k] = {b, m};
          }
          if (d < best_d[b][m]) {
            best_d[b][m] = d;
            best[b][m] = {a, k};
          }
        }
      }
    }
  }
  std::vector<std::array<Link, 4>> links(quads.size());
  for (int a = 0; a < n; ++a) {
    for (int k = 0; k < 4; ++k) {
      const Link l = best[a][k];
      if (l.quad >= 0 && best[l.quad][l.vertex].quad == a && best[l.quad][l.vertex].vertex == k) links[a][k] = l;
    }
  }
  return links;
}

struct Component {
  std::map<Lattice, Eigen::Vector2d> corners;  // linked lattice points -> image position
  std::map<Lattice, Eigen::Vector2d> lone;     // lattice points at one quad vertex only
  std::map<Lattice, bool> filled;              // lone points used to fill holes
  bool consistent = true;
};

// Breadth-first walk giving each quad of a group its lattice cell and the lattice
// point of each vertex.
Component walk(const std::vector<Quad>& quads, const std::vector<std::array<Link, 4>>& links, int seed,
               std::vector<int>& visited) {
  Component c;
  std::vector<Lattice> cell(quads.size());
  std::vector<int> shift(quads.size(), 0);
  std::map<Lattice, int> owner;
  std::vector<int> queue = {seed};
  visited[seed] = 1;
  cell[seed] = {0, 0};
  owner[cell[seed]] = seed;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int a = queue[head];
    for (int k = 0; k < 4; ++k) {
      const Link l = links[a][k];
      const int o = (k + shift[a]) % 4;
      const Lattice point = {cell[a].first + kOffset[o].first, cell[a].second + kOffset[o].second};
      if (l.quad < 0) {
        c.lone[point] = quads[a].vertices[k];
        continue;
      }
      const Lattice nb_cell = {cell[a].first + 2 * kOffset[o].first - 1, cell[a].second + 2 * kOffset[o].second - 1};
      const int nb_shift = ((o + 2 - l.vertex) % 4 + 4) % 4;
      if (visited[l.quad]) {
        if (cell[l.quad] != nb_cell || shift[l.quad] != nb_shift) c.consistent = false;
      } else {
        visited[l.quad] = 1;
        cell[l.quad] = nb_cell;
        shift[l.quad] = nb_shift;
        if (!owner.emplace(nb_cell, l.quad).second) c.consistent = false;
        queue.push_back(l.quad);
      }
      if (a < l.quad) c.corners[point] = (quads[a].vertices[k] + quads[l.quad].vertices[l.vertex]) / 2;
    }
  }
  return c;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Orders a complete rectangle of lattice points (see the header for the rule).
struct Ordered {
  std::vector<Eigen::Vector2d> points;
  std::vector<bool> filled;
};

std::optional<Ordered> order(const Component& c, BoardSize size, Lattice lo) {
  struct Candidate {
    std::vector<Eigen::Vector2d> points;
    std::vector<bool> filled;
    bool dark_first = false;
  };
  std::vector<Candidate> candidates;
  const int w = size.columns, h = size.rows;
  // The eight symmetries of a rectangle: axis images (ax, ay) of board i and j.
  for (int swap = 0; swap < 2; ++swap) {
    for (int si = -1; si <= 1; si += 2) {
      for (int sj = -1; sj <= 1; sj += 2) {
        const Lattice ax = swap ? Lattice{0, si} : Lattice{si, 0};
        const Lattice ay = swap ? Lattice{sj, 0} : Lattice{0, sj};
        // Origin so that the mapped rectangle starts at `lo`.
        const int min_a = std::min(0, ax.first * (w - 1)) + std::min(0, ay.first * (h - 1));
        const int min_b = std::min(0, ax.second * (w - 1)) + std::min(0, ay.second * (h - 1));
        const Lattice origin = {lo.first - min_a, lo.second - min_b};
        Candidate cand;
        bool complete = true;
        for (int j = 0; j < h && complete; ++j) {
          for (int i = 0; i < w && complete; ++i) {
            const Lattice p = {origin.first + ax.first * i + ay.first * j,
                               origin.second + ax.second * i + ay.second * j};
            const auto it = c.corners.find(p);
            complete = it != c.corners.end();
            if (complete) {
              cand.points.push_back(it->second);
              cand.filled.push_back(c.filled.count(p) > 0);
            }
          }
        }
        if (!complete) continue;
        const auto& p = cand.points;
        if (cross(p[w - 1] - p[0], p[(h - 1) * w] - p[0]) <= 0) continue;
        // The cell outside corner 0, diagonally away from the grid.
        const int da = -(ax.first + ay.first), db = -(ax.second + ay.second);
        const int cell_a = origin.first + (da - 1) / 2, cell_b = origin.second + (db - 1) / 2;
        cand.dark_first = ((cell_a + cell_b) % 2 + 2) % 2 == 0;
        candidates.push_back(std::move(cand));
      }
    }
  }
  if (candidates.empty()) return std::nullopt;
  const bool colour_decides = (w + h) % 2 == 1;
  const auto better = [&](const Candidate& a, const Candidate& b) {
    if (colour_decides && a.dark_first != b.dark_first) return a.dark_first;
    if (std::abs(a.points[0].y() - b.points[0].y()) > 1e-9) return a.points[0].y() < b.points[0].y();
    return a.points[0].x() < b.points[0].x();
  };
  const Candidate* pick = &candidates[0];
  for (const auto& cand : candidates) {
    if (better(cand, *pick)) pick = &cand;
  }
  return Ordered{pick->points, pick->filled};
}

}  // namespace

GridSearch assemble_grid(const std::vector<Quad>& quads, BoardSize size) {
  GridSearch out;
  const auto links = link_vertices(quads);
  std::vector<int> visited(quads.size(), 0);
  for (std::size_t seed = 0; seed < quads.size(); ++seed) {
    if (visited[seed]) continue;
    Component c = walk(quads, links, static_cast<int>(seed), visited);
    if (!c.consistent || c.corners.empty()) continue;
    Lattice lo = c.corners.begin()->first, hi = lo;
    for (const auto& [p, pos] : c.corners) {
      lo = {std::min(lo.first, p.first), std::min(lo.second, p.second)};
      hi = {std::max(hi.first, p.first), std::max(hi.second, p.second)};
    }
    // A dark square lost to glare or blur leaves holes inside the grid; its
    // neighbours' vertices still mark those corners. Only holes are filled: the
    // grid's extent comes from linked corners alone, so a lost row of squares
    // is never guessed back.
    for (const auto& [p, pos] : c.lone) {
      const bool inside = p.first >= lo.first && p.first <= hi.first && p.second >= lo.second && p.second <= hi.second;
      if (inside && c.corners.emplace(p, pos).second) c.filled[p] = true;
    }
    const int span_a = hi.first - lo.first + 1, span_b = hi.second - lo.second + 1;
    if (c.corners.size() >= 2) {
      LinkedGroup g;
      g.long_side = std::max(span_a, span_b);
      g.short_side = std::min(span_a, span_b);
      g.corners = c.corners.size();
      out.groups.push_back(g);
    }
    const bool fits =
        (span_a == size.columns && span_b == size.rows) || (span_a == size.rows && span_b == size.columns);
    if (!fits || c.corners.size() != static_cast<std::size_t>(size.corner_count())) continue;
    auto ordered = order(c, size, lo);
    if (ordered && !out.corners) {
      out.corners = std::move(ordered->points);
      out.filled = std::move(ordered->filled);
    }
  }
  return out;
}

}  // namespace fabmark::calibration
