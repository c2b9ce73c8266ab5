// SPDX-License-Identifier: MIT
// Camera blocks: OpenCV's calibration-output keys, checked against what a physical
// camera can have.
#include <cmath>

#include "app/rig/rig_file_io.hpp"

namespace fabmark::rig::io {

cv::Mat to_mat(const Eigen::Matrix3d& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
  return out;
}

cv::Mat to_mat(const Eigen::Vector3d& v) { return (cv::Mat_<double>(3, 1) << v.x(), v.y(), v.z()); }

Eigen::Matrix3d to_matrix3(const cv::Mat& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  return out;
}

Eigen::Vector3d to_vector3(const cv::Mat& m) { return {m.at<double>(0), m.at<double>(1), m.at<double>(2)}; }

Status read_intrinsics(const yaml::Fields& f, geometry::PinholeCamera& cam, bool distortion) {
  cv::Mat size, k;
  FABMARK_TRY(f.matrix("image_size", 1, 2, size));
  const double w = size.at<double>(0), h = size.at<double>(1);
  if (w != std::floor(w) || h != std::floor(h) || w < 8 || h < 8 || w > 16384 || h > 16384)
    return f.error(ErrorCode::out_of_range, "image_size", "[%g, %g]: expected two integers from 8 to 16384", w, h);
  cam.width = static_cast<int>(w);
  cam.height = static_cast<int>(h);
  FABMARK_TRY(f.matrix("camera_matrix", 3, 3, k));
  if (k.at<double>(0, 1) != 0 || k.at<double>(1, 0) != 0 || k.at<double>(2, 0) != 0 || k.at<double>(2, 1) != 0 ||
      std::abs(k.at<double>(2, 2) - 1) > 1e-9) {
    return f.error(ErrorCode::invalid_argument, "camera_matrix",
                   "expected [fx 0 cx; 0 fy cy; 0 0 1] (zero skew, last row 0 0 1)");
  }
  cam.fx = k.at<double>(0, 0);
  cam.fy = k.at<double>(1, 1);
  cam.cx = k.at<double>(0, 2);
  cam.cy = k.at<double>(1, 2);
  // From a 170-degree fisheye (f ~ 0.15 w) to a long telephoto (f ~ 50 w); outside
  // that the number is a typo or a unit error, not a lens.
  const double side = std::max(w, h);
  for (const double fl : {cam.fx, cam.fy}) {
    if (!(fl >= 0.05 * side && fl <= 50 * side))
      return f.error(ErrorCode::out_of_range, "camera_matrix",
                     "focal length %g px: expected %g to %g for a %gx%g image", fl, 0.05 * side, 50 * side, w, h);
  }
  if (!(cam.cx >= 0 && cam.cx <= w - 1 && cam.cy >= 0 && cam.cy <= h - 1))
    return f.error(ErrorCode::out_of_range, "camera_matrix", "principal point (%g, %g) lies outside the %gx%g image",
                   cam.cx, cam.cy, w, h);
  cam.distortion = {};
  if (distortion) {
    cv::Mat d;
    FABMARK_TRY(f.matrix("distortion_coefficients", 1, 5, d));
    cam.distortion = {d.at<double>(0), d.at<double>(1), d.at<double>(2), d.at<double>(3), d.at<double>(4)};
    // Radial terms of real lenses stay within a few units (wide angle: k1 ~ -0.4,
    // k3 up to tens); tangential ones are small decentring, well below 0.1.
    const auto& c = cam.distortion;
    if (std::abs(c.k1) > 100 || std::abs(c.k2) > 100 || std::abs(c.k3) > 1000 || std::abs(c.p1) > 1 ||
        std::abs(c.p2) > 1) {
      return f.error(ErrorCode::out_of_range, "distortion_coefficients",
                     "k1 k2 p1 p2 k3 = %g %g %g %g %g: expected |k1|,|k2| <= 100, |k3| <= 1000, |p1|,|p2| <= 1", c.k1,
                     c.k2, c.p1, c.p2, c.k3);
    }
  }
  return Status::ok();
}

Status read_pose(const yaml::Fields& f, geometry::RigidTransform& pose, yaml::Need need) {
  if (need == yaml::Need::optional && !f.has("R") && !f.has("T")) return Status::ok();
  cv::Mat r, t;
  FABMARK_TRY(f.matrix("R", 3, 3, r));
  FABMARK_TRY(f.matrix("T", 3, 1, t));
  const Eigen::Matrix3d rot = to_matrix3(r);
  // Files carry 16 significant digits; 1e-6 allows hand-edited examples.
  if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-6 || rot.determinant() < 0)
    return f.error(ErrorCode::invalid_argument, "R", "expected a rotation matrix (orthonormal, determinant +1)");
  pose.R = rot;
  pose.t = to_vector3(t);
  return Status::ok();
}

Result<CameraBlock> read_camera_block(const yaml::Fields& f) {
  const std::span<const yaml::Key> keys = calibration_keys();
  FABMARK_TRY(f.only_keys(yaml::keys_under(keys, "<camera>/")));
  CameraBlock c;
  FABMARK_TRY(read_intrinsics(f, c.camera, true));
  FABMARK_TRY(read_pose(f, c.from_ir_left, yaml::Need::required));
  FABMARK_TRY(f.number(yaml::key_at(keys, "<camera>/reprojection_error"), c.rms));
  FABMARK_TRY(f.integer(yaml::key_at(keys, "<camera>/views_used"), c.views));
  FABMARK_TRY(f.flag("pose_calibrated", c.pose_calibrated));
  return c;
}

void write_intrinsics(cv::FileStorage& fs, const geometry::PinholeCamera& c, bool distortion) {
  fs << "image_size" << cv::Size(c.width, c.height);
  fs << "camera_matrix" << to_mat(c.K());
  if (distortion) {
    const auto& d = c.distortion;
    fs << "distortion_coefficients" << (cv::Mat_<double>(5, 1) << d.k1, d.k2, d.p1, d.p2, d.k3);
  }
}

void write_pose(cv::FileStorage& fs, const geometry::RigidTransform& p) {
  fs << "R" << to_mat(p.R) << "T" << to_mat(p.t);
}

void write_camera_block(cv::FileStorage& fs, const char* key, const CameraBlock& c) {
  fs << key << "{";
  write_intrinsics(fs, c.camera, true);
  write_pose(fs, c.from_ir_left);
  fs << "reprojection_error" << c.rms << "views_used" << c.views << "pose_calibrated" << (c.pose_calibrated ? 1 : 0);
  fs << "}";
}

}  // namespace fabmark::rig::io
