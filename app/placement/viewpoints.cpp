// SPDX-License-Identifier: MIT
#include "app/placement/viewpoints.hpp"

#include <cmath>
#include <numbers>

#include "app/placement/rng.hpp"

namespace fabmark::placement {
namespace {

double radical_inverse(int index, int base) {
  double result = 0, f = 1.0 / base;
  for (int i = index; i > 0; i /= base, f /= base) result += f * (i % base);
  return result;
}

}  // namespace

Eigen::Matrix3d working_axes(const geometry::StereoPair& pair, const Eigen::Vector3d& working_centre_left) {
  const Eigen::Vector3d c_right = -(pair.right_from_left.R.transpose() * pair.right_from_left.t);
  const Eigen::Vector3d z = (working_centre_left - 0.5 * c_right).normalized();
  const Eigen::Vector3d x = (c_right - c_right.dot(z) * z).normalized();
  Eigen::Matrix3d axes;
  axes << x, z.cross(x), z;
  return axes;
}

namespace {

// The viewpoint whose rig is seen from the object at elevation asin(z) and
// `azimuth`, with `roll` about the line of sight, the object at the working
// centre + G offset.
Viewpoint viewpoint_at(const Eigen::Matrix3d& G, const Eigen::Vector3d& working_centre_left,
                       const Eigen::Vector3d& object_centre_model, double z, double azimuth_rad, double roll_rad,
                       const Eigen::Vector3d& offset) {
  Viewpoint v;
  const double elevation_rad = std::asin(z);
  v.elevation_rad = elevation_rad;
  v.azimuth_rad = azimuth_rad;
  v.roll_rad = roll_rad;
  v.offset = offset;
  // The model-frame basis that lands on the grid axes: e3 the line of sight (from
  // the rig to the object), e2 the model's down (image y is down), e1 = e2 x e3.
  const Eigen::Vector3d to_rig(std::cos(elevation_rad) * std::cos(azimuth_rad),
                               std::cos(elevation_rad) * std::sin(azimuth_rad), z);
  const Eigen::Vector3d e3 = -to_rig;
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d e2 = (down - down.dot(e3) * e3).normalized();
  const Eigen::Vector3d e1 = e2.cross(e3);
  Eigen::Matrix3d basis;
  basis << e1, e2, e3;
  const Eigen::Matrix3d roll = geometry::rotation_from_axis_angle(G.col(2) * roll_rad);
  v.model_to_left.R = roll * G * basis.transpose();
  v.model_to_left.t = working_centre_left + G * offset - v.model_to_left.R * object_centre_model;
  return v;
}

}  // namespace

std::vector<Viewpoint> make_viewpoints(const geometry::StereoPair& pair, const Eigen::Vector3d& working_centre_left,
                                       const Eigen::Vector3d& object_centre_model, const ViewpointConfig& config) {
  const Eigen::Matrix3d G = working_axes(pair, working_centre_left);
  const double golden_angle = std::numbers::pi * (3 - std::sqrt(5.0));
  const double z_min = std::sin(config.elevation_min_rad), z_max = std::sin(config.elevation_max_rad);
  std::vector<Viewpoint> out;
  out.reserve(static_cast<std::size_t>(std::max(0, config.count)));
  for (int i = 0; i < config.count; ++i) {
    const double z = z_min + (z_max - z_min) * (i + 0.5) / config.count;
    const Eigen::Vector3d h(radical_inverse(i + 1, 2), radical_inverse(i + 1, 3), radical_inverse(i + 1, 5));
    out.push_back(viewpoint_at(G, working_centre_left, object_centre_model, z,
                               std::remainder(i * golden_angle, 2 * std::numbers::pi),
                               config.roll_max_rad * (2 * std::fmod((i + 1) * 0.6180339887498949, 1.0) - 1),
                               config.offset_min + (config.offset_max - config.offset_min).cwiseProduct(h)));
  }
  return out;
}

std::vector<Viewpoint> draw_viewpoints(const geometry::StereoPair& pair, const Eigen::Vector3d& working_centre_left,
                                       const Eigen::Vector3d& object_centre_model, const ViewpointConfig& config,
                                       std::uint64_t seed) {
  const Eigen::Matrix3d G = working_axes(pair, working_centre_left);
  const double z_min = std::sin(config.elevation_min_rad), z_max = std::sin(config.elevation_max_rad);
  std::vector<Viewpoint> out;
  out.reserve(static_cast<std::size_t>(std::max(0, config.count)));
  for (int i = 0; i < config.count; ++i) {
    // One stream per viewpoint: the i-th is the same whatever the count.
    Rng rng(seed, 0x4e1d0, static_cast<std::uint64_t>(i));
    const double z = rng.uniform(z_min, z_max);
    const double azimuth = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const double roll = rng.uniform(-config.roll_max_rad, config.roll_max_rad);
    Eigen::Vector3d u;
    for (int k = 0; k < 3; ++k) u(k) = rng.uniform();
    out.push_back(viewpoint_at(G, working_centre_left, object_centre_model, z, azimuth, roll,
                               config.offset_min + (config.offset_max - config.offset_min).cwiseProduct(u)));
  }
  return out;
}

}  // namespace fabmark::placement
