// SPDX-License-Identifier: MIT
#include "app/markers/paper_objects.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <numbers>

#include "app/geometry/mesh_io.hpp"
#include "app/geometry/primitives.hpp"

namespace fabmark::markers {

Result<geometry::TriangleMesh> make_paper_bunny(const std::string& bunny_ply) {
  auto mesh = geometry::read_mesh(bunny_ply);
  if (!mesh) return mesh.status();
  const Eigen::Vector3f ext = mesh->bounds().size();
  // Candidate rotations: the file's y (up) to z, then any quarter turn about z;
  // also the identity family. Keep the best log-extent match (see header).
  const Eigen::Matrix3f up_to_z = Eigen::AngleAxisf(std::numbers::pi_v<float> / 2, Eigen::Vector3f::UnitX()).matrix();
  double best_cost = 1e30;
  Eigen::Matrix3f best_R = Eigen::Matrix3f::Identity();
  for (const Eigen::Matrix3f& base : {Eigen::Matrix3f(Eigen::Matrix3f::Identity()), up_to_z}) {
    for (int q = 0; q < 4; ++q) {
      const Eigen::Matrix3f R =
          Eigen::AngleAxisf(static_cast<float>(q) * std::numbers::pi_v<float> / 2, Eigen::Vector3f::UnitZ()).matrix() *
          base;
      const Eigen::Vector3f e = (R * ext).cwiseAbs();
      double mean = 0;
      std::array<double, 3> lr{};
      for (int k = 0; k < 3; ++k) mean += lr[static_cast<std::size_t>(k)] = std::log(kBunnyBox[k] / e(k));
      mean /= 3;
      double cost = 0;
      for (double v : lr) cost += (v - mean) * (v - mean);
      // Prefer standing up (file's y to z) on ties: the bunny sits on its feet.
      if (cost < best_cost - 1e-9) best_cost = cost, best_R = R;
    }
  }
  mesh->transform(best_R, Eigen::Vector3f::Zero());
  const Eigen::Vector3f e = mesh->bounds().size();
  double log_scale = 0;
  for (int k = 0; k < 3; ++k) log_scale += std::log(kBunnyBox[k] / e(k)) / 3;
  const auto s = static_cast<float>(std::exp(log_scale));
  // Scale about the box's centre, then stand it on z = 0 centred in x and y.
  const geometry::Bounds b = mesh->bounds();
  const Eigen::Vector3f c = b.centre();
  for (auto& v : mesh->vertices) v = (v - c) * s;
  const float z0 = mesh->bounds().min.z();
  for (auto& v : mesh->vertices) v.z() -= z0;
  mesh->compute_vertex_normals();
  return mesh;
}

Result<geometry::TriangleMesh> load_object(const std::string& what, const std::string& bunny_ply) {
  if (what == "cone") return geometry::make_cone();
  if (what == "bunny") return make_paper_bunny(bunny_ply);
  return geometry::read_mesh(what);
}

}  // namespace fabmark::markers
