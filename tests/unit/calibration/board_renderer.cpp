// SPDX-License-Identifier: MIT
#include "board_renderer.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

namespace fabmark::calibration::testing {

BoardRenderer::BoardRenderer(const geometry::PinholeCamera& camera, BoardSize board, double square,
                             const RenderSettings& settings)
    : camera_(camera), board_(board), square_(square), settings_(settings) {
  const int s = settings_.supersampling;
  // Jittered (stratified) sub-pixel positions: a regular grid would quantise
  // the position of edges parallel to the pixel axes to 1/s pixel.
  std::mt19937 rng(settings_.seed);
  std::uniform_real_distribution<double> jitter(0.0, 1.0);
  rays_.resize(static_cast<std::size_t>(camera.width) * camera.height * s * s);
  std::size_t k = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      for (int a = 0; a < s; ++a) {
        for (int b = 0; b < s; ++b) {
          // Sub-pixel positions in a pixel whose centre is at integer (u, v).
          const Eigen::Vector2d px(u - 0.5 + (b + jitter(rng)) / s, v - 0.5 + (a + jitter(rng)) / s);
          const auto n = camera.pixel_to_normalized(px);
          rays_[k++] = n ? Eigen::Vector2f(n->cast<float>())
                         : Eigen::Vector2f::Constant(std::numeric_limits<float>::quiet_NaN());
        }
      }
    }
  }
}

cv::Mat BoardRenderer::render(const geometry::RigidTransform& pose) const {
  const int s = settings_.supersampling;
  const Eigen::Matrix3d rt = pose.R.transpose();
  const Eigen::Vector3d normal = pose.R.col(2);
  const double nt = normal.dot(pose.t);
  const double lo_x = -(1 + settings_.margin) * square_, hi_x = (board_.columns + settings_.margin) * square_;
  const double lo_y = -(1 + settings_.margin) * square_, hi_y = (board_.rows + settings_.margin) * square_;
  cv::Mat out(camera_.height, camera_.width, CV_8U);
  std::mt19937 rng(settings_.seed);
  std::normal_distribution<double> noise(0.0, settings_.noise_sigma > 0 ? settings_.noise_sigma : 1.0);
  std::size_t k = 0;
  for (int v = 0; v < camera_.height; ++v) {
    for (int u = 0; u < camera_.width; ++u) {
      double sum = 0;
      for (int q = 0; q < s * s; ++q) {
        const Eigen::Vector2f& n = rays_[k++];
        double value = 60;  // background: a darkish room
        const Eigen::Vector3d d(n.x(), n.y(), 1.0);
        const double nd = normal.dot(d);
        if (std::isfinite(n.x()) && std::abs(nd) > 1e-12 && nt / nd > 0) {
          const Eigen::Vector3d b = rt * (d * (nt / nd) - pose.t);
          if (b.x() >= lo_x && b.x() <= hi_x && b.y() >= lo_y && b.y() <= hi_y) {
            value = 215;
            // Cell (a, c) spans [a, a+1) x [c, c+1) squares; the cell outside
            // inner corner 0, (-1, -1), is dark (the detector's origin rule).
            const double cx = std::floor(b.x() / square_), cy = std::floor(b.y() / square_);
            if (cx >= -1 && cx <= board_.columns - 1 && cy >= -1 && cy <= board_.rows - 1 &&
                std::fmod(std::abs(cx + cy), 2.0) < 0.5) {
              value = 25;
            }
          }
        }
        sum += value;
      }
      double g = sum / (s * s);
      if (settings_.noise_sigma > 0) g += noise(rng);
      out.at<unsigned char>(v, u) = static_cast<unsigned char>(std::clamp(std::lround(g), 0L, 255L));
    }
  }
  return out;
}

std::vector<Eigen::Vector2d> BoardRenderer::corners(const geometry::RigidTransform& pose) const {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : board_points(board_, square_)) {
    const auto px = camera_.project(pose.apply(p));
    out.push_back(px ? *px : Eigen::Vector2d::Constant(NAN));
  }
  return out;
}

geometry::RigidTransform board_pose(BoardSize board, double square, const Eigen::Vector3d& centre, double rx, double ry,
                                    double rz) {
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Eigen::Vector3d mid((board.columns - 1) * square / 2, (board.rows - 1) * square / 2, 0);
  return {r, centre - r * mid};
}

}  // namespace fabmark::calibration::testing
