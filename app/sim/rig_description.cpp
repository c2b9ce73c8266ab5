// SPDX-License-Identifier: MIT
#include "app/sim/rig_description.hpp"

#include <cmath>
#include <opencv2/core.hpp>

#include "app/sim/yaml_file.hpp"
#include "platform/atomic_file.hpp"

namespace fabmark::sim {
namespace {

Eigen::Matrix3d rot_y(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}

// Rotation whose z axis points from `eye` to `target` with image-down (+y) kept
// close to world +y: the usual camera "look at".
Eigen::Matrix3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d world_from_cam;
  world_from_cam.col(0) = x;
  world_from_cam.col(1) = y;
  world_from_cam.col(2) = z;
  return world_from_cam;
}

}  // namespace

RigDescription RigDescription::paper_default() {
  RigDescription rig;
  // IR pair: 200 mm baseline, both axes through the working centre W, 500 mm from
  // each camera. f = 1800 px keeps the 3 x 3 x 2 grid of 50 mm cells plus a 127 mm
  // object inside both 1280 x 960 images.
  geometry::PinholeCamera ir;
  ir.width = 1280;
  ir.height = 960;
  ir.fx = ir.fy = 1800;
  ir.cx = 639.5;
  ir.cy = 479.5;
  ir.distortion = {-0.08, 0.05, 0.0, 0.0, 0.0};
  rig.ir.left = ir;
  rig.ir.right = ir;
  rig.ir.right.cx = 641.0;
  rig.ir.right.cy = 478.0;
  const double b = 200, range = 500;
  const double alpha = std::asin(b / 2 / range);
  // World frame: midpoint of the cameras at the origin, W on +z.
  const Eigen::Vector3d c_left(-b / 2, 0, 0), c_right(b / 2, 0, 0);
  const Eigen::Matrix3d world_from_left = rot_y(alpha), world_from_right = rot_y(-alpha);
  rig.ir.right_from_left.R = world_from_right.transpose() * world_from_left;
  rig.ir.right_from_left.t = world_from_right.transpose() * (c_left - c_right);
  rig.working_centre_left = Eigen::Vector3d(0, 0, range);
  const Eigen::Vector3d w_world = world_from_left * rig.working_centre_left + c_left;

  // RGB camera and projector share an optical centre (beam splitter), 1000 mm from
  // W (paper section 4.2: "approximately 1000 mm"), above and behind the IR pair.
  const Eigen::Vector3d c_rgb = w_world + Eigen::Vector3d(0, -150, -1000).normalized() * 1000.0;
  const Eigen::Matrix3d world_from_rgb = look_at(c_rgb, w_world);
  rig.rgb_from_left.R = world_from_rgb.transpose() * world_from_left;
  rig.rgb_from_left.t = world_from_rgb.transpose() * (c_left - c_rgb);
  rig.rgb.width = 1280;
  rig.rgb.height = 960;
  rig.rgb.fx = rig.rgb.fy = 3600;
  rig.rgb.cx = 639.5;
  rig.rgb.cy = 479.5;
  rig.projector.width = 1280;
  rig.projector.height = 800;
  rig.projector.fx = rig.projector.fy = 3200;
  rig.projector.cx = 639.5;
  rig.projector.cy = 399.5;

  // Two IR sources beside and above the pair so self-shadows fall behind the object
  // (section 4.1), close enough that the fall-off across the object is visible.
  for (double side : {-1.0, 1.0}) {
    IrSource s;
    const Eigen::Vector3d p_world(side * 250, -150, 50);
    s.position_left = world_from_left.transpose() * (p_world - c_left);
    s.intensity = 0.45;
    rig.ir_sources.push_back(s);
  }
  rig.ir_sensor = {8, 0.8, 0.04, 0.6};
  rig.rgb_sensor = {8, 0.6, 0.03, 0.5};
  rig.radiometry.V << 0.80, 0.06, 0.02, 0.05, 0.85, 0.07, 0.01, 0.05, 0.78;
  rig.radiometry.E = Eigen::Vector3d(0.03, 0.03, 0.035);
  rig.radiometry.reference_distance_mm = 1000;
  return rig;
}

namespace {

// FileStorage helpers that name the key in every error.
class RigReader {
 public:
  RigReader(const cv::FileStorage& fs, const std::string& path) : fs_(fs), path_(path) {}

  Status matrix(const cv::FileNode& parent, const char* parent_name, const char* key, int rows, int cols,
                cv::Mat& out) const {
    const cv::FileNode n = parent[key];
    if (n.empty()) return missing(parent_name, key);
    cv::Mat m;
    try {
      n >> m;
    } catch (const cv::Exception&) {
      m.release();
    }
    if (m.empty() && (n.isSeq())) {
      std::vector<double> v;
      for (const auto& e : n) v.push_back(e.isReal() || e.isInt() ? static_cast<double>(e) : std::nan(""));
      if (static_cast<int>(v.size()) == rows * cols) m = cv::Mat(v, true).reshape(1, rows);
    }
    if (m.empty() || m.total() != static_cast<std::size_t>(rows * cols)) {
      return Status::error(ErrorCode::parse_error, "%s: key '%s/%s': expected a %dx%d matrix", path_.c_str(),
                           parent_name, key, rows, cols);
    }
    m.convertTo(out, CV_64F);
    out = out.reshape(1, rows);
    if (!cv::checkRange(out)) {
      return Status::error(ErrorCode::invalid_argument, "%s: key '%s/%s': values must be finite", path_.c_str(),
                           parent_name, key);
    }
    return Status::ok();
  }

  Status number(const cv::FileNode& parent, const char* parent_name, const char* key, double lo, double hi, double& out,
                bool required = false) const {
    const cv::FileNode n = parent[key];
    if (n.empty()) return required ? missing(parent_name, key) : Status::ok();
    if (!n.isReal() && !n.isInt()) {
      return Status::error(ErrorCode::parse_error, "%s: key '%s/%s': expected a number", path_.c_str(), parent_name,
                           key);
    }
    const double v = static_cast<double>(n);
    if (!(v >= lo && v <= hi)) {
      return Status::error(ErrorCode::out_of_range, "%s: key '%s/%s' = %g: expected %g to %g", path_.c_str(),
                           parent_name, key, v, lo, hi);
    }
    out = v;
    return Status::ok();
  }

  Status camera(const char* name, geometry::PinholeCamera& cam, bool with_distortion = true) const {
    const cv::FileNode node = fs_[name];
    if (node.empty()) return missing("", name);
    cv::Mat k, d, size;
    FABMARK_TRY(matrix(node, name, "camera_matrix", 3, 3, k));
    FABMARK_TRY(matrix(node, name, "image_size", 1, 2, size));
    if (with_distortion && !node["distortion_coefficients"].empty()) {
      FABMARK_TRY(matrix(node, name, "distortion_coefficients", 1, 5, d));
      cam.distortion = {d.at<double>(0), d.at<double>(1), d.at<double>(2), d.at<double>(3), d.at<double>(4)};
    } else {
      cam.distortion = {};
    }
    cam.fx = k.at<double>(0, 0);
    cam.fy = k.at<double>(1, 1);
    cam.cx = k.at<double>(0, 2);
    cam.cy = k.at<double>(1, 2);
    cam.width = static_cast<int>(size.at<double>(0));
    cam.height = static_cast<int>(size.at<double>(1));
    if (cam.fx <= 0 || cam.fy <= 0) {
      return Status::error(ErrorCode::invalid_argument, "%s: key '%s/camera_matrix': fx and fy must be > 0",
                           path_.c_str(), name);
    }
    if (cam.width < 8 || cam.height < 8 || cam.width > 16384 || cam.height > 16384) {
      return Status::error(ErrorCode::out_of_range, "%s: key '%s/image_size': [%d, %d]; expected 8 to 16384 each",
                           path_.c_str(), name, cam.width, cam.height);
    }
    return Status::ok();
  }

  Status pose(const char* name, geometry::RigidTransform& out) const {
    const cv::FileNode node = fs_[name];
    cv::Mat r, t;
    FABMARK_TRY(matrix(node, name, "R", 3, 3, r));
    FABMARK_TRY(matrix(node, name, "T", 3, 1, t));
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) out.R(i, j) = r.at<double>(i, j);
      out.t(i) = t.at<double>(i);
    }
    if ((out.R * out.R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || out.R.determinant() < 0) {
      return Status::error(ErrorCode::invalid_argument, "%s: key '%s/R': not a rotation matrix (R R^T != I or det < 0)",
                           path_.c_str(), name);
    }
    return Status::ok();
  }

  Status sensor(const char* name, SensorModel& s) const {
    const cv::FileNode node = fs_[name];
    if (node.empty()) return Status::ok();
    double bits = s.bits;
    FABMARK_TRY(number(node, name, "bits", 8, 10, bits));
    if (bits != 8 && bits != 10) {
      return Status::error(ErrorCode::invalid_argument, "%s: key '%s/bits': expected 8 or 10", path_.c_str(), name);
    }
    s.bits = static_cast<int>(bits);
    FABMARK_TRY(number(node, name, "read_noise", 0, 100, s.read_noise));
    FABMARK_TRY(number(node, name, "shot_noise", 0, 10, s.shot_noise));
    FABMARK_TRY(number(node, name, "blur_sigma_px", 0, 10, s.blur_sigma_px));
    return Status::ok();
  }

  [[nodiscard]] Status missing(const char* parent, const char* key) const {
    return Status::error(ErrorCode::not_found, "%s: missing key '%s%s%s'", path_.c_str(), parent, *parent ? "/" : "",
                         key);
  }

 private:
  const cv::FileStorage& fs_;
  std::string path_;
};

void write_camera(cv::FileStorage& fs, const char* name, const geometry::PinholeCamera& c, bool distortion) {
  fs << name << "{";
  fs << "camera_matrix" << cv::Mat(cv::Matx33d(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1));
  if (distortion) {
    const auto& d = c.distortion;
    fs << "distortion_coefficients" << cv::Mat(cv::Matx<double, 1, 5>(d.k1, d.k2, d.p1, d.p2, d.k3));
  }
  fs << "image_size" << cv::Mat(cv::Matx12d(c.width, c.height));
}

void write_pose(cv::FileStorage& fs, const geometry::RigidTransform& p) {
  cv::Matx33d r;
  cv::Matx31d t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = p.R(i, j);
    t(i) = p.t(i);
  }
  fs << "R" << cv::Mat(r) << "T" << cv::Mat(t);
}

void write_sensor(cv::FileStorage& fs, const char* name, const SensorModel& s) {
  fs << name << "{"
     << "bits" << s.bits << "read_noise" << s.read_noise << "shot_noise" << s.shot_noise << "blur_sigma_px"
     << s.blur_sigma_px << "}";
}

}  // namespace

Result<RigDescription> read_rig(const std::string& path) {
  cv::FileStorage fs;
  FABMARK_TRY(open_yaml(path, 16 << 20, fs));
  const RigReader r(fs, path);
  RigDescription rig = RigDescription::paper_default();
  FABMARK_TRY(r.camera("ir_left", rig.ir.left));
  FABMARK_TRY(r.camera("ir_right", rig.ir.right));
  FABMARK_TRY(r.pose("ir_right", rig.ir.right_from_left));
  if (!fs["rgb"].empty()) {
    FABMARK_TRY(r.camera("rgb", rig.rgb));
    FABMARK_TRY(r.pose("rgb", rig.rgb_from_left));
  }
  if (!fs["projector"].empty()) FABMARK_TRY(r.camera("projector", rig.projector, false));
  const cv::FileNode sources = fs["ir_sources"];
  if (!sources.empty()) {
    if (!sources.isSeq()) {
      return Status::error(ErrorCode::parse_error, "%s: key 'ir_sources': expected a list", path.c_str());
    }
    rig.ir_sources.clear();
    for (const auto& s : sources) {
      IrSource src;
      cv::Mat p;
      FABMARK_TRY(r.matrix(s, "ir_sources[]", "position", 3, 1, p));
      src.position_left = Eigen::Vector3d(p.at<double>(0), p.at<double>(1), p.at<double>(2));
      FABMARK_TRY(r.number(s, "ir_sources[]", "intensity", 0, 100, src.intensity, true));
      rig.ir_sources.push_back(src);
    }
  }
  const cv::FileNode root = fs.root();
  FABMARK_TRY(r.number(root, "", "ir_ambient", 0, 10, rig.ir_ambient));
  FABMARK_TRY(r.number(root, "", "ir_background", 0, 10, rig.ir_background));
  FABMARK_TRY(r.number(root, "", "frame_rate_hz", 1, 1000, rig.frame_rate_hz));
  FABMARK_TRY(r.sensor("ir_sensor", rig.ir_sensor));
  FABMARK_TRY(r.sensor("rgb_sensor", rig.rgb_sensor));
  const cv::FileNode rad = fs["radiometry"];
  if (!rad.empty()) {
    cv::Mat v, e;
    FABMARK_TRY(r.matrix(rad, "radiometry", "V", 3, 3, v));
    FABMARK_TRY(r.matrix(rad, "radiometry", "E", 3, 1, e));
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) rig.radiometry.V(i, j) = v.at<double>(i, j);
      rig.radiometry.E(i) = e.at<double>(i);
    }
    FABMARK_TRY(r.number(rad, "radiometry", "reference_distance_mm", 1, 1e5, rig.radiometry.reference_distance_mm));
    FABMARK_TRY(r.number(rad, "radiometry", "projector_psf_sigma_px", 0, 10, rig.radiometry.projector_psf_sigma_px));
    if (std::abs(rig.radiometry.V.determinant()) < 1e-9) {
      return Status::error(ErrorCode::invalid_argument, "%s: key 'radiometry/V': the colour-mixing matrix is singular",
                           path.c_str());
    }
  }
  return rig;
}

Status write_rig(const std::string& path, const RigDescription& rig) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  // The calibration's rig file (app/calibration/README.md) plus the virtual rig's
  // own keys: `fabmark calibrate` output and this file are read by both readers.
  fs << "fabmark_rig_version" << 1 << "square_size" << 1.0;
  write_camera(fs, "ir_left", rig.ir.left, true);
  write_pose(fs, geometry::RigidTransform{});
  fs << "pose_calibrated" << 1;
  fs << "}";
  write_camera(fs, "ir_right", rig.ir.right, true);
  write_pose(fs, rig.ir.right_from_left);
  fs << "pose_calibrated" << 1;
  fs << "}";
  write_camera(fs, "rgb", rig.rgb, true);
  write_pose(fs, rig.rgb_from_left);
  fs << "pose_calibrated" << 1;
  fs << "}";
  write_camera(fs, "projector", rig.projector, false);
  fs << "}";
  fs << "ir_sources"
     << "[";
  for (const auto& s : rig.ir_sources) {
    fs << "{"
       << "position" << cv::Mat(cv::Matx31d(s.position_left.x(), s.position_left.y(), s.position_left.z()))
       << "intensity" << s.intensity << "}";
  }
  fs << "]";
  fs << "ir_ambient" << rig.ir_ambient << "ir_background" << rig.ir_background << "frame_rate_hz" << rig.frame_rate_hz;
  write_sensor(fs, "ir_sensor", rig.ir_sensor);
  write_sensor(fs, "rgb_sensor", rig.rgb_sensor);
  cv::Matx33d v;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v(i, j) = rig.radiometry.V(i, j);
  const auto& e = rig.radiometry.E;
  fs << "radiometry"
     << "{"
     << "V" << cv::Mat(v) << "E" << cv::Mat(cv::Matx31d(e.x(), e.y(), e.z())) << "reference_distance_mm"
     << rig.radiometry.reference_distance_mm << "projector_psf_sigma_px" << rig.radiometry.projector_psf_sigma_px
     << "}";
  return write_file_atomic(path, fs.releaseAndGetString());
}

}  // namespace fabmark::sim
