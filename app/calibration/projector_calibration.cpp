// SPDX-License-Identifier: MIT
#include "app/calibration/projector_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "app/calibration/homography.hpp"

namespace fabmark::calibration {
namespace {

Eigen::Vector2d apply(const Eigen::Matrix3d& h, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1);
  return q.head<2>() / q.z();
}

// A decoding error (a flipped bit at a stripe edge, an inter-reflection) is a
// speckle or a thin line: its code disagrees with the median code of its 3 x 3
// neighbourhood, which a smooth surface keeps within a pixel or two of each code.
bool agrees_with_neighbours(const compensation::PixelMap& map, int x, int y, double tolerance_px) {
  std::array<int, 9> xs{}, ys{};
  int n = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int u = x + dx, v = y + dy;
      if (u < 0 || v < 0 || u >= map.camera_width || v >= map.camera_height) continue;
      const std::int32_t p = map.projector_of_camera[static_cast<std::size_t>(v) * map.camera_width + u];
      if (p < 0) continue;
      xs[static_cast<std::size_t>(n)] = p % map.projector_width;
      ys[static_cast<std::size_t>(n)] = p / map.projector_width;
      ++n;
    }
  }
  if (n < 3) return false;  // too few decoded neighbours to vouch for it
  const auto mid = static_cast<std::ptrdiff_t>(n / 2);
  const std::int32_t self = map.projector_of_camera[static_cast<std::size_t>(y) * map.camera_width + x];
  std::nth_element(xs.begin(), xs.begin() + mid, xs.begin() + n);
  std::nth_element(ys.begin(), ys.begin() + mid, ys.begin() + n);
  return std::abs(self % map.projector_width - xs[static_cast<std::size_t>(mid)]) <= tolerance_px + 1 &&
         std::abs(self / map.projector_width - ys[static_cast<std::size_t>(mid)]) <= tolerance_px + 1;
}

}  // namespace

Result<ProjectorCorners> corners_in_projector(const BoardCorners& camera_corners, const compensation::PixelMap& map,
                                              const LocalHomographyOptions& options, const std::string& name) {
  ProjectorCorners out;
  std::vector<Eigen::Vector2d> cam, proj, cam_in, proj_in;
  double sum_sq = 0;
  std::size_t fitted = 0;
  for (std::size_t k = 0; k < camera_corners.size(); ++k) {
    const Eigen::Vector2d& c = camera_corners[k];
    const int cx = static_cast<int>(std::lround(c.x())), cy = static_cast<int>(std::lround(c.y()));
    cam.clear();
    proj.clear();
    for (int y = std::max(0, cy - options.half_window); y <= std::min(map.camera_height - 1, cy + options.half_window);
         ++y) {
      for (int x = std::max(0, cx - options.half_window); x <= std::min(map.camera_width - 1, cx + options.half_window);
           ++x) {
        const std::int32_t p = map.projector_of_camera[static_cast<std::size_t>(y) * map.camera_width + x];
        if (p < 0 || !agrees_with_neighbours(map, x, y, options.outlier_px)) continue;
        cam.emplace_back(x, y);
        proj.emplace_back(p % map.projector_width, p / map.projector_width);
      }
    }
    if (static_cast<int>(cam.size()) < options.min_points) {
      out.failed_corner = static_cast<int>(k);
      return Status::error(ErrorCode::not_found,
                           "%s: corner %zu at (%.0f, %.0f): %zu decoded pixels around it (need %d): the projector "
                           "does not light this part of the board, or the Gray code has too little contrast there",
                           name.c_str(), k, c.x(), c.y(), cam.size(), options.min_points);
    }
    auto h = fit_homography(cam, proj);
    if (!h) return Status(h.status()).prefix("%s: corner %zu: ", name.c_str(), k);
    // Refits without the codes that disagree: the cut starts at three times the
    // median residual (gross errors of a flipped high bit pull a least-squares fit
    // far off) and tightens to `outlier_px` over a few passes.
    std::vector<double> residuals;
    double cut = 0;
    for (int pass = 0; pass < 6 && cut != options.outlier_px; ++pass) {
      residuals.clear();
      for (std::size_t i = 0; i < cam.size(); ++i) residuals.push_back((apply(*h, cam[i]) - proj[i]).norm());
      std::vector<double> sorted = residuals;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
      cut = std::max(options.outlier_px, 3 * sorted[sorted.size() / 2]);
      cam_in.clear();
      proj_in.clear();
      for (std::size_t i = 0; i < cam.size(); ++i) {
        if (residuals[i] > cut) continue;
        cam_in.push_back(cam[i]);
        proj_in.push_back(proj[i]);
      }
      if (static_cast<int>(cam_in.size()) < options.min_points) break;
      h = fit_homography(cam_in, proj_in);
      if (!h) return Status(h.status()).prefix("%s: corner %zu: ", name.c_str(), k);
    }
    if (static_cast<int>(cam_in.size()) < options.min_points) {
      out.failed_corner = static_cast<int>(k);
      return Status::error(ErrorCode::not_found,
                           "%s: corner %zu at (%.0f, %.0f): only %zu of %zu decoded pixels agree with one plane: the "
                           "decoding is noisy there (raise the projector's brightness or lower the ambient light)",
                           name.c_str(), k, c.x(), c.y(), cam_in.size(), cam.size());
    }
    for (std::size_t i = 0; i < cam_in.size(); ++i) sum_sq += (apply(*h, cam_in[i]) - proj_in[i]).squaredNorm();
    fitted += cam_in.size();
    // Projector pixel centres at integers, as the decoded codes are (the camera's
    // convention, ARCHITECTURE.md).
    out.projector.push_back(apply(*h, c));
  }
  out.fit_rms_px = fitted > 0 ? std::sqrt(sum_sq / static_cast<double>(fitted)) : 0;
  return out;
}

Result<ProjectorCalibration> calibrate_projector(const std::vector<ProjectorView>& views, BoardSize size, double square,
                                                 int camera_width, int camera_height, int projector_width,
                                                 int projector_height) {
  if (views.size() < 3)
    return Status::error(ErrorCode::invalid_argument,
                         "projector calibration: %zu board poses; Zhang's method needs at least 3 (5 or more tilted "
                         "differently is better)",
                         views.size());
  std::vector<BoardCorners> cam, proj;
  std::vector<StereoView> pairs;
  for (const auto& v : views) {
    cam.push_back(v.camera);
    proj.push_back(v.projector);
    pairs.push_back(StereoView{v.camera, v.projector});
  }
  ProjectorCalibration out;
  auto c = calibrate_camera(cam, size, square, camera_width, camera_height);
  if (!c) return Status(c.status()).prefix("camera: ");
  out.camera = std::move(*c);
  auto p = calibrate_camera(proj, size, square, projector_width, projector_height);
  if (!p) return Status(p.status()).prefix("projector: ");
  out.projector = std::move(*p);
  auto s = calibrate_stereo(out.camera.camera, out.projector.camera, pairs, size, square, StereoIntrinsics::refined);
  if (!s) return Status(s.status()).prefix("camera-projector pair: ");
  out.stereo = std::move(*s);
  return out;
}

// The share of camera pixels inside the board's outer corners that decoded.
double decoded_fraction_in_board(const BoardCorners& c, BoardSize b, const compensation::PixelMap& m) {
  const int w = b.columns, h = b.rows;
  const std::vector<cv::Point> hull = {{static_cast<int>(c[0].x()), static_cast<int>(c[0].y())},
                                       {static_cast<int>(c[w - 1].x()), static_cast<int>(c[w - 1].y())},
                                       {static_cast<int>(c[w * h - 1].x()), static_cast<int>(c[w * h - 1].y())},
                                       {static_cast<int>(c[w * (h - 1)].x()), static_cast<int>(c[w * (h - 1)].y())}};
  cv::Mat mask = cv::Mat::zeros(m.camera_height, m.camera_width, CV_8U);
  cv::fillConvexPoly(mask, hull, cv::Scalar(255));
  std::size_t inside = 0, decoded = 0;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask.at<std::uint8_t>(y, x) == 0) continue;
      ++inside;
      decoded += m.projector_of_camera[static_cast<std::size_t>(y) * m.camera_width + x] >= 0 ? 1 : 0;
    }
  }
  return inside > 0 ? static_cast<double>(decoded) / static_cast<double>(inside) : 0;
}

// The decoded map as a picture: projector column in red, row in green, black where
// nothing decoded; the board's corners as white dots.
cv::Mat decoded_map_picture(const compensation::PixelMap& m, const BoardCorners& corners) {
  cv::Mat out(m.camera_height, m.camera_width, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      const std::int32_t p = m.projector_of_camera[static_cast<std::size_t>(y) * m.camera_width + x];
      if (p < 0) continue;
      out.at<cv::Vec3b>(y, x) =
          cv::Vec3b(96, static_cast<std::uint8_t>(255 * (p / m.projector_width) / m.projector_height),
                    static_cast<std::uint8_t>(255 * (p % m.projector_width) / m.projector_width));
    }
  }
  for (const auto& k : corners) cv::circle(out, cv::Point2d(k.x(), k.y()), 3, cv::Scalar(255, 255, 255), -1);
  return out;
}

}  // namespace fabmark::calibration

namespace fabmark::calibration {

Result<CoaxialProjector> coaxial_projector(const compensation::PixelMap& map, const geometry::PinholeCamera& camera,
                                           int stride) {
  std::vector<Eigen::Vector2d> rays, pixels;
  for (int y = 0; y < map.camera_height; y += stride) {
    for (int x = 0; x < map.camera_width; x += stride) {
      const std::int32_t code = map.projector_of_camera[static_cast<std::size_t>(y) * map.camera_width + x];
      if (code < 0) continue;
      const auto n = camera.pixel_to_normalized(Eigen::Vector2d(x, y));
      if (!n) continue;
      rays.push_back(*n);
      // A decoded code is the projector pixel whose area holds the point: its centre.
      pixels.push_back(Eigen::Vector2d(code % map.projector_width, code / map.projector_width));
    }
  }
  if (rays.size() < 100)
    return Status::error(ErrorCode::not_found, "coaxial projector: only %zu decoded pixels (100 needed)", rays.size());
  // DLT on Hartley-normalised coordinates, through the 9 x 9 normal matrix.
  const auto normaliser = [](const std::vector<Eigen::Vector2d>& p) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& q : p) mean += q;
    mean /= static_cast<double>(p.size());
    double spread = 0;
    for (const auto& q : p) spread += (q - mean).norm();
    const double s = std::sqrt(2.0) * static_cast<double>(p.size()) / std::max(spread, 1e-12);
    Eigen::Matrix3d T;
    T << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
    return T;
  };
  const Eigen::Matrix3d Ta = normaliser(rays), Tb = normaliser(pixels);
  Eigen::Matrix<double, 9, 9> ata = Eigen::Matrix<double, 9, 9>::Zero();
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Eigen::Vector3d a = Ta * rays[i].homogeneous(), b = Tb * pixels[i].homogeneous();
    Eigen::Matrix<double, 9, 1> r1, r2;
    r1 << 0, 0, 0, -a.x(), -a.y(), -a.z(), b.y() * a.x(), b.y() * a.y(), b.y() * a.z();
    r2 << a.x(), a.y(), a.z(), 0, 0, 0, -b.x() * a.x(), -b.x() * a.y(), -b.x() * a.z();
    ata += r1 * r1.transpose() + r2 * r2.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(ata);
  const Eigen::Matrix<double, 9, 1> h = eig.eigenvectors().col(0);
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Eigen::Matrix3d H = Tb.inverse() * Hn * Ta;
  if (H.determinant() < 0) H = -H;
  // RQ: H = K R with K upper triangular (positive diagonal), R a rotation.
  Eigen::Matrix3d P;
  P << 0, 0, 1, 0, 1, 0, 1, 0, 0;
  const Eigen::Matrix3d A = P * H;
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(A.transpose());
  const Eigen::Matrix3d Q = qr.householderQ();
  const Eigen::Matrix3d U = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::Matrix3d K = P * U.transpose() * P, R = P * Q.transpose();
  const Eigen::Matrix3d D = K.diagonal().cwiseSign().asDiagonal();
  K = K * D;
  R = D * R;
  if (R.determinant() < 0) R = -R;  // H is known up to sign
  K /= K(2, 2);
  CoaxialProjector out;
  out.projector.width = map.projector_width;
  out.projector.height = map.projector_height;
  out.projector.fx = K(0, 0);
  out.projector.fy = K(1, 1);
  out.projector.cx = K(0, 2);
  out.projector.cy = K(1, 2);
  out.R_from_camera = R;
  double sum = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Eigen::Vector3d q = K * R * rays[i].homogeneous();
    sum += (q.hnormalized() - pixels[i]).squaredNorm();
  }
  out.points = rays.size();
  out.rms_px = std::sqrt(sum / static_cast<double>(rays.size()));
  return out;
}

}  // namespace fabmark::calibration
