// SPDX-License-Identifier: MIT
// The cross-hair check of hil_boot_devices (the paper's second evaluation,
// section 4.2: projected cross-hairs against the printed markers), run inside the
// emulated machine on what vkms scanned out:
//   hil_crosshairs --rig RIG.yaml --layout L.yaml --truth NNNN_truth.yaml
//                  --image SCANOUT.ppm [--max-mean-px 1]
// Each marker of the layout is put at the pose the virtual rig rendered the IR
// pair at (the truth file) and projected into the projector with the rig file's
// projector model: where its cross-hair belongs. The cross-hair found in the
// scan-out copy is compared with it (crosshair_score.hpp). Prints one line per
// marker and a summary; exit 0 when at least three cross-hairs are scored, none is
// missing and their mean distance is within the bound.
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "app/markers/layout_io.hpp"
#include "app/rig/rig_file.hpp"
#include "platform/atomic_file.hpp"
#include "tests/hil/crosshair_score.hpp"

namespace {

using fabmark::Result;
using fabmark::Status;

struct Ppm {
  int width = 0;
  int height = 0;
  std::string rgb;  // R, G, B per pixel
  [[nodiscard]] bool lit(int x, int y) const {
    const auto* p = reinterpret_cast<const unsigned char*>(rgb.data()) + (static_cast<std::size_t>(y) * width + x) * 3;
    return p[0] > 127 || p[1] > 127 || p[2] > 127;
  }
};

// Binary PPM as fabmarkd's scan-out copy writes it: "P6\n<w> <h>\n255\n" + pixels.
Result<Ppm> read_ppm(const std::string& path) {
  auto text = fabmark::read_file(path, std::size_t{64} << 20);
  if (!text) return text.status();
  Ppm p;
  int header = 0;
  if (std::sscanf(text->c_str(), "P6 %d %d 255%n", &p.width, &p.height, &header) != 2 || header <= 0 || p.width <= 0 ||
      p.height <= 0)
    return Status::error(fabmark::ErrorCode::parse_error, "%s: not a binary PPM (P6, maxval 255)", path.c_str());
  ++header;  // the one whitespace byte after the maxval
  const std::size_t need = static_cast<std::size_t>(p.width) * p.height * 3;
  if (text->size() < header + need)
    return Status::error(fabmark::ErrorCode::parse_error, "%s: %zu pixel bytes, %dx%d needs %zu", path.c_str(),
                         text->size() - header, p.width, p.height, need);
  p.rgb = text->substr(static_cast<std::size_t>(header), need);
  return p;
}

Result<fabmark::geometry::RigidTransform> read_truth_pose(const std::string& path) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    return Status::error(fabmark::ErrorCode::parse_error, "%s: %s", path.c_str(), e.what());
  }
  cv::Mat r, t;
  if (fs.isOpened()) {
    fs["pose"]["R"] >> r;
    fs["pose"]["t"] >> t;
  }
  if (r.rows != 3 || r.cols != 3 || t.total() != 3)
    return Status::error(fabmark::ErrorCode::parse_error, "%s: no pose: {R, t} (fabmark sim render's truth)",
                         path.c_str());
  fabmark::geometry::RigidTransform pose;
  for (int i = 0; i < 3; ++i) {
    pose.t(i) = t.at<double>(i);
    for (int j = 0; j < 3; ++j) pose.R(i, j) = r.at<double>(i, j);
  }
  return pose;
}

const char* option(int argc, char** argv, const char* name, const char* fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const char* rig_path = option(argc, argv, "--rig", nullptr);
  const char* layout_path = option(argc, argv, "--layout", nullptr);
  const char* truth_path = option(argc, argv, "--truth", nullptr);
  const char* image_path = option(argc, argv, "--image", nullptr);
  const double max_mean = std::atof(option(argc, argv, "--max-mean-px", "1"));
  if (rig_path == nullptr || layout_path == nullptr || truth_path == nullptr || image_path == nullptr) {
    std::fprintf(stderr,
                 "usage: hil_crosshairs --rig RIG.yaml --layout L.yaml --truth TRUTH.yaml --image SCANOUT.ppm "
                 "[--max-mean-px 1]\n");
    return 2;
  }
  auto file = fabmark::rig::read_rig_file(rig_path);
  auto cal = file ? fabmark::rig::appliance_calibration(*file, rig_path)
                  : Result<fabmark::rig::ApplianceCalibration>(file.status());
  auto layout = fabmark::markers::read_layout(layout_path);
  auto pose = read_truth_pose(truth_path);
  auto image = read_ppm(image_path);
  for (const Status& s : {cal.status(), layout.status(), pose.status(), image.status()}) {
    if (!s) {
      std::fprintf(stderr, "hil_crosshairs: %s\n", s.c_str());
      return 2;
    }
  }
  if (image->width != cal->projector.width || image->height != cal->projector.height) {
    std::fprintf(stderr, "hil_crosshairs: the scan-out is %dx%d, the projector block %dx%d\n", image->width,
                 image->height, cal->projector.width, cal->projector.height);
    return 1;
  }
  // Where each front-facing marker's cross-hair belongs (the stage draws those).
  const fabmark::geometry::RigidTransform to_projector = cal->projector_from_left * *pose;
  std::vector<Eigen::Vector2d> where;
  std::vector<int> index;
  for (std::size_t i = 0; i < layout->markers.size(); ++i) {
    const auto& m = layout->markers[i];
    const Eigen::Vector3d x = to_projector.apply(m.centre);
    if ((to_projector.R * m.normal).dot(x) >= 0) continue;
    const auto px = cal->projector.project(x);
    if (!px) continue;
    where.push_back(*px);
    index.push_back(static_cast<int>(i));
  }
  const auto lit = [&](int x, int y) { return image->lit(x, y); };
  const fabmark::hil::CrosshairScore score =
      fabmark::hil::score_crosshairs(lit, image->width, image->height, where, index);
  for (const std::string& line : score.lines) std::printf("%s\n", line.c_str());
  std::printf("cross-hairs: %d scored, mean %.2f px, max %.2f px, %d missing, %d too close to another to score\n",
              score.scored, score.mean_px, score.worst_px, score.missing, score.crowded);
  return score.scored >= 3 && score.missing == 0 && score.mean_px <= max_mean ? 0 : 1;
}
