// SPDX-License-Identifier: MIT
#include "app/compensation/surface_texture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace fabmark::compensation {
namespace {

Eigen::Vector3f hue_to_rgb(float h) noexcept {
  h = h - std::floor(h);
  const float r = std::clamp(std::fabs(h * 6.f - 3.f) - 1.f, 0.f, 1.f);
  const float g = std::clamp(2.f - std::fabs(h * 6.f - 2.f), 0.f, 1.f);
  const float b = std::clamp(2.f - std::fabs(h * 6.f - 4.f), 0.f, 1.f);
  return {r, g, b};
}

// A repeatable pseudo-random point in each unit cell (integer hash, no state).
Eigen::Vector3f cell_point(int x, int y, int z) noexcept {
  auto h = static_cast<std::uint32_t>(x) * 73856093u ^ static_cast<std::uint32_t>(y) * 19349663u ^
           static_cast<std::uint32_t>(z) * 83492791u;
  const auto next = [&h] {
    h ^= h << 13;
    h ^= h >> 17;
    h ^= h << 5;
    return static_cast<float>(h & 0xffffu) / 65535.f;
  };
  return {next(), next(), next()};
}

// Distances to the nearest and second-nearest jittered cell point (a Worley /
// cellular texture, Worley 1996), in cell units.
std::array<float, 2> worley(const Eigen::Vector3f& p) noexcept {
  const int cx = static_cast<int>(std::floor(p.x())), cy = static_cast<int>(std::floor(p.y())),
            cz = static_cast<int>(std::floor(p.z()));
  float d1 = 1e9f, d2 = 1e9f;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const Eigen::Vector3f q =
            Eigen::Vector3f(static_cast<float>(cx + dx), static_cast<float>(cy + dy), static_cast<float>(cz + dz)) +
            cell_point(cx + dx, cy + dy, cz + dz);
        const float d = (q - p).norm();
        if (d < d1) {
          d2 = d1;
          d1 = d;
        } else if (d < d2) {
          d2 = d;
        }
      }
  return {d1, d2};
}

}  // namespace

const char* to_string(Pattern p) noexcept {
  switch (p) {
    case Pattern::rainbow: return "rainbow";
    case Pattern::brick: return "brick";
    case Pattern::giraffe: return "giraffe";
    case Pattern::cheetah: return "cheetah";
    case Pattern::checker: return "checker";
    case Pattern::uniform: return "uniform";
  }
  return "?";
}

std::optional<Pattern> parse_pattern(const std::string& name) noexcept {
  for (const Pattern p :
       {Pattern::rainbow, Pattern::brick, Pattern::giraffe, Pattern::cheetah, Pattern::checker, Pattern::uniform}) {
    if (name == to_string(p)) return p;
  }
  return std::nullopt;
}

const char* pattern_names() noexcept { return "rainbow, brick, giraffe, cheetah, checker, uniform"; }

Eigen::Vector3f SurfaceTexture::colour(const Eigen::Vector3f& p) const noexcept {
  const float s = std::max(scale_mm, 0.5f);
  switch (pattern) {
    case Pattern::rainbow: {
      const float around = std::atan2(p.y(), p.x()) / (2.f * std::numbers::pi_v<float>);
      const float up = (p.z() - z_min) / std::max(z_max - z_min, 1e-3f);
      return in_range(hue_to_rgb(around + height_turns * up));
    }
    case Pattern::brick: {
      // Courses of height s along z, bricks 2 s long around the axis (arc length at
      // the point's radius), every other course shifted by half a brick; mortar
      // joints of s / 8.
      const float course = std::floor(p.z() / s);
      const float along = std::atan2(p.y(), p.x()) * std::hypot(p.x(), p.y()) / (2 * s) +
                          (static_cast<int>(course) % 2 == 0 ? 0.f : 0.5f);
      const float fz = p.z() / s - course, fa = along - std::floor(along);
      const float joint = 0.125f;
      const bool mortar = fz < joint || fa < joint / 2;
      // Each brick a slightly different red (its cell's hash).
      const float shade = cell_point(static_cast<int>(std::floor(along)), static_cast<int>(course), 0).x();
      return in_range(mortar ? Eigen::Vector3f(0.85f, 0.82f, 0.75f)
                             : Eigen::Vector3f(0.75f + 0.2f * shade, 0.25f + 0.1f * shade, 0.15f));
    }
    case Pattern::giraffe: {
      // Brown patches (cells) parted by cream lines where two cells meet.
      const auto d = worley(p / (1.5f * s));
      return in_range(d[1] - d[0] < 0.12f ? Eigen::Vector3f(0.95f, 0.88f, 0.70f)
                                          : Eigen::Vector3f(0.62f, 0.32f, 0.08f));
    }
    case Pattern::cheetah: {
      // Dark spots on tan.
      const auto d = worley(p / s);
      return in_range(d[0] < 0.28f ? Eigen::Vector3f(0.08f, 0.06f, 0.04f) : Eigen::Vector3f(0.92f, 0.70f, 0.38f));
    }
    case Pattern::checker: {
      const auto parity = static_cast<int>(std::floor(p.x() / s) + std::floor(p.y() / s) + std::floor(p.z() / s));
      return in_range((parity & 1) != 0 ? Eigen::Vector3f::Ones() : Eigen::Vector3f::Zero());
    }
    case Pattern::uniform:
      return Eigen::Vector3f(uniform_rgb[0], uniform_rgb[1], uniform_rgb[2]).cwiseMax(low).cwiseMin(high);
  }
  return Eigen::Vector3f::Constant(low);
}

}  // namespace fabmark::compensation
