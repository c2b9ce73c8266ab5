// SPDX-License-Identifier: MIT
#include "app/geometry/surface_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace fabmark::geometry {

std::vector<SurfaceSample> sample_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  std::vector<SurfaceSample> out;
  if (mesh.triangles.empty() || count == 0) return out;
  std::vector<double> cdf(mesh.triangles.size());
  double total = 0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    total += mesh.face_area(i);
    cdf[i] = total;
  }
  if (!(total > 0)) return out;
  // mt19937_64 is specified bit-exactly by the standard; the conversion to [0,1)
  // is done here (not by a distribution) so results match across libraries.
  std::mt19937_64 rng(seed);
  auto uniform = [&rng]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double target = uniform() * total;
    const auto it = std::upper_bound(cdf.begin(), cdf.end(), target);
    const auto tri = static_cast<std::uint32_t>(std::min<std::size_t>(it - cdf.begin(), cdf.size() - 1));
    const double r1 = std::sqrt(uniform()), r2 = uniform();
    const auto& t = mesh.triangles[tri];
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector3d p = (1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c;
    out.push_back({p.cast<float>(), mesh.face_normal(tri), tri});
  }
  return out;
}

}  // namespace fabmark::geometry
