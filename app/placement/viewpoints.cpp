// SPDX-License-Identifier: MIT
#include "app/placement/viewpoints.hpp"

#include <cmath>
#include <numbers>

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

std::vector<Viewpoint> make_viewpoints(const geometry::StereoPair& pair, const Eigen::Vector3d& working_centre_left,
                                       const Eigen::Vector3d& object_centre_model, const ViewpointConfig& config) {
  const Eigen::Matrix3d G = working_axes(pair, working_centre_left);
  const double golden_angle = std::numbers::pi * (3 - std::sqrt(5.0));
  const double z_min = std::sin(config.elevation_min_rad), z_max = std::sin(config.elevation_max_rad);
  std::vector<Viewpoint> out;
  out.reserve(static_cast<std::size_t>(std::max(0, config.count)));
  for (int i = 0; i < config.count; ++i) {
    Viewpoint v;
    const double z = z_min + (z_max - z_min) * (i + 0.5) / config.count;
    v.elevation_rad = std::asin(z);
    v.azimuth_rad = std::remainder(i * golden_angle, 2 * std::numbers::pi);
    v.roll_rad = config.roll_max_rad * (2 * std::fmod((i + 1) * 0.6180339887498949, 1.0) - 1);
    const Eigen::Vector3d h(radical_inverse(i + 1, 2), radical_inverse(i + 1, 3), radical_inverse(i + 1, 5));
    v.offset = config.offset_min + (config.offset_max - config.offset_min).cwiseProduct(h);
    // The model-frame basis that lands on the grid axes: e3 the line of sight (from
    // the rig to the object), e2 the model's down (image y is down), e1 = e2 x e3.
    const Eigen::Vector3d to_rig(std::cos(v.elevation_rad) * std::cos(v.azimuth_rad),
                                 std::cos(v.elevation_rad) * std::sin(v.azimuth_rad), z);
    const Eigen::Vector3d e3 = -to_rig;
    const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d e2 = (down - down.dot(e3) * e3).normalized();
    const Eigen::Vector3d e1 = e2.cross(e3);
    Eigen::Matrix3d basis;
    basis << e1, e2, e3;
    const Eigen::Matrix3d roll = geometry::rotation_from_axis_angle(G.col(2) * v.roll_rad);
    v.model_to_left.R = roll * G * basis.transpose();
    v.model_to_left.t = working_centre_left + G * v.offset - v.model_to_left.R * object_centre_model;
    out.push_back(v);
  }
  return out;
}

}  // namespace fabmark::placement
