// SPDX-License-Identifier: MIT
#include "app/calibration/rig_file.hpp"

#include <cmath>
#include <opencv2/core.hpp>

#include "platform/atomic_file.hpp"

namespace fabmark::calibration {
namespace {

constexpr int kVersion = 1;
constexpr const char* kCameraKeys[] = {"ir_left", "ir_right", "rgb"};

cv::Mat to_mat(const Eigen::Matrix3d& m) {
  cv::Mat out(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.at<double>(r, c) = m(r, c);
  }
  return out;
}

void write_camera(cv::FileStorage& fs, const char* key, const RigCamera& c) {
  fs << key << "{";
  fs << "image_size" << cv::Size(c.camera.width, c.camera.height);
  fs << "camera_matrix" << to_mat(c.camera.K());
  const auto& d = c.camera.distortion;
  fs << "distortion_coefficients" << (cv::Mat_<double>(5, 1) << d.k1, d.k2, d.p1, d.p2, d.k3);
  fs << "R" << to_mat(c.from_ir_left.R);
  fs << "T" << (cv::Mat_<double>(3, 1) << c.from_ir_left.t.x(), c.from_ir_left.t.y(), c.from_ir_left.t.z());
  fs << "reprojection_error" << c.rms;
  fs << "views_used" << c.views;
  fs << "pose_calibrated" << (c.pose_calibrated ? 1 : 0);
  fs << "}";
}

// Reading: cv::FileStorage reports malformed input by throwing cv::Exception;
// the throw stays inside these functions and becomes a Status.
Status bad(const std::string& name, const std::string& key, const char* expectation) {
  return Status::error(ErrorCode::parse_error, "%s: %s: expected %s", name.c_str(), key.c_str(), expectation);
}

Result<cv::Mat> read_matrix(const cv::FileNode& parent, const std::string& name, const std::string& block,
                            const char* key, int rows, int cols, const char* expectation) {
  const std::string path = block + "/" + key;
  const cv::FileNode node = parent[key];
  if (node.empty() || node.isNone()) {
    return Status::error(ErrorCode::not_found, "%s: %s: missing (expected %s)", name.c_str(), path.c_str(),
                         expectation);
  }
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    return bad(name, path, expectation);
  }
  if (m.empty() || m.channels() != 1 || m.total() != static_cast<std::size_t>(rows * cols)) {
    return bad(name, path, expectation);
  }
  if (!(m.rows == rows && m.cols == cols) && !(m.rows == cols && m.cols == rows && (rows == 1 || cols == 1))) {
    return bad(name, path, expectation);
  }
  cv::Mat d;
  m.convertTo(d, CV_64F);
  for (std::size_t k = 0; k < d.total(); ++k) {
    if (!std::isfinite(d.at<double>(static_cast<int>(k)))) return bad(name, path, expectation);
  }
  return d.reshape(1, rows);
}

Result<RigCamera> read_camera(const cv::FileNode& node, const std::string& name, const std::string& block) {
  if (!node.isMap()) return bad(name, block, "a map with camera_matrix, distortion_coefficients, image_size, R, T");
  RigCamera c;
  const cv::FileNode size = node["image_size"];
  if (size.empty() || !size.isSeq() || size.size() != 2 || !size[0].isInt() || !size[1].isInt() ||
      static_cast<int>(size[0]) <= 0 || static_cast<int>(size[1]) <= 0) {
    return bad(name, block + "/image_size", "[width, height], two positive integers");
  }
  c.camera.width = static_cast<int>(size[0]);
  c.camera.height = static_cast<int>(size[1]);

  auto k =
      read_matrix(node, name, block, "camera_matrix", 3, 3, "a 3x3 matrix [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  if (!k) return k.status();
  const cv::Mat& km = *k;
  if (!(km.at<double>(0, 0) > 0) || !(km.at<double>(1, 1) > 0) || std::abs(km.at<double>(2, 2) - 1) > 1e-9 ||
      km.at<double>(1, 0) != 0 || km.at<double>(2, 0) != 0 || km.at<double>(2, 1) != 0 || km.at<double>(0, 1) != 0) {
    return bad(name, block + "/camera_matrix", "a 3x3 matrix [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  }
  c.camera.fx = km.at<double>(0, 0);
  c.camera.fy = km.at<double>(1, 1);
  c.camera.cx = km.at<double>(0, 2);
  c.camera.cy = km.at<double>(1, 2);

  auto d = read_matrix(node, name, block, "distortion_coefficients", 5, 1, "5 numbers k1 k2 p1 p2 k3");
  if (!d) return d.status();
  c.camera.distortion = {d->at<double>(0), d->at<double>(1), d->at<double>(2), d->at<double>(3), d->at<double>(4)};

  auto r = read_matrix(node, name, block, "R", 3, 3, "a 3x3 rotation matrix");
  if (!r) return r.status();
  Eigen::Matrix3d rot;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rot(i, j) = r->at<double>(i, j);
  }
  // Files carry 16 significant digits; 1e-6 allows hand-edited examples.
  if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-6 || rot.determinant() < 0) {
    return bad(name, block + "/R", "a 3x3 rotation matrix (orthonormal, determinant +1)");
  }
  c.from_ir_left.R = rot;
  auto t = read_matrix(node, name, block, "T", 3, 1, "3 numbers (translation, board units)");
  if (!t) return t.status();
  c.from_ir_left.t = Eigen::Vector3d(t->at<double>(0), t->at<double>(1), t->at<double>(2));

  const cv::FileNode rms = node["reprojection_error"];
  if (!rms.empty()) {
    if (!rms.isReal() && !rms.isInt()) return bad(name, block + "/reprojection_error", "a number (pixels)");
    c.rms = static_cast<double>(rms);
  }
  const cv::FileNode views = node["views_used"];
  if (!views.empty()) {
    if (!views.isInt() || static_cast<int>(views) < 0) return bad(name, block + "/views_used", "a whole number >= 0");
    c.views = static_cast<int>(views);
  }
  const cv::FileNode pose = node["pose_calibrated"];
  if (!pose.empty()) {
    if (!pose.isInt() || (static_cast<int>(pose) != 0 && static_cast<int>(pose) != 1)) {
      return bad(name, block + "/pose_calibrated", "0 or 1");
    }
    c.pose_calibrated = static_cast<int>(pose) == 1;
  }
  return c;
}

Result<double> optional_number(const cv::FileNode& root, const char* key, double fallback, const std::string& name) {
  const cv::FileNode n = root[key];
  if (n.empty()) return fallback;
  if (!n.isReal() && !n.isInt()) return bad(name, key, "a number");
  return static_cast<double>(n);
}

}  // namespace

Result<std::string> format_rig(const Rig& rig) {
  try {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "fabmark_rig_version" << kVersion;
    fs << "square_size" << rig.square_size;
    fs << "stereo_reprojection_error" << rig.stereo_rms;
    fs << "rgb_reprojection_error" << rig.rgb_rms;
    const std::optional<RigCamera>* cams[] = {&rig.ir_left, &rig.ir_right, &rig.rgb};
    for (int k = 0; k < 3; ++k) {
      if (*cams[k]) write_camera(fs, kCameraKeys[k], **cams[k]);
    }
    return fs.releaseAndGetString();
  } catch (const cv::Exception& e) {
    return Status::error(ErrorCode::internal, "rig file: cv::FileStorage failed: %s", e.what());
  }
}

Status write_rig(const std::string& path, const Rig& rig) {
  if (!rig.ir_left && !rig.ir_right && !rig.rgb) {
    return Status::error(ErrorCode::invalid_argument, "%s: a rig file needs at least one camera", path.c_str());
  }
  auto text = format_rig(rig);
  if (!text) return text.status();
  return write_file_atomic(path, std::string_view(*text));
}

Result<Rig> parse_rig(const std::string& text, const std::string& name) {
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception&) {
    return Status::error(ErrorCode::parse_error, "%s: not a YAML file cv::FileStorage can read", name.c_str());
  }
  if (!fs.isOpened()) return Status::error(ErrorCode::parse_error, "%s: not a readable YAML file", name.c_str());
  try {
    const cv::FileNode root = fs.root();
    const cv::FileNode version = root["fabmark_rig_version"];
    if (version.empty() || !version.isInt() || static_cast<int>(version) != kVersion) {
      return bad(name, "fabmark_rig_version", "1");
    }
    Rig rig;
    auto square = optional_number(root, "square_size", 1.0, name);
    if (!square) return square.status();
    if (!(*square > 0)) return bad(name, "square_size", "a number > 0");
    rig.square_size = *square;
    auto stereo = optional_number(root, "stereo_reprojection_error", 0.0, name);
    if (!stereo) return stereo.status();
    rig.stereo_rms = *stereo;
    auto rgb = optional_number(root, "rgb_reprojection_error", 0.0, name);
    if (!rgb) return rgb.status();
    rig.rgb_rms = *rgb;
    std::optional<RigCamera>* cams[] = {&rig.ir_left, &rig.ir_right, &rig.rgb};
    for (int k = 0; k < 3; ++k) {
      const cv::FileNode node = root[kCameraKeys[k]];
      if (node.empty()) continue;
      auto c = read_camera(node, name, kCameraKeys[k]);
      if (!c) return c.status();
      *cams[k] = *c;
    }
    if (!rig.ir_left && !rig.ir_right && !rig.rgb) {
      return Status::error(ErrorCode::not_found, "%s: no camera block (expected ir_left, ir_right and/or rgb)",
                           name.c_str());
    }
    return rig;
  } catch (const cv::Exception&) {
    return Status::error(ErrorCode::parse_error, "%s: malformed rig file", name.c_str());
  }
}

Result<Rig> read_rig(const std::string& path) {
  auto text = read_file(path, std::size_t{1} << 20);
  if (!text) return text.status();
  return parse_rig(*text, path);
}

}  // namespace fabmark::calibration
