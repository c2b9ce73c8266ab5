// SPDX-License-Identifier: MIT
// Shared by the fabrication tests: a scratch folder, the paper's cone with a
// small evenly spread layout, and the darkness a re-imported colour stands for.
#pragma once

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include "app/fabrication/export_options.hpp"
#include "app/fabrication/exporter.hpp"
#include "app/geometry/mesh.hpp"
#include "app/geometry/primitives.hpp"
#include "app/markers/layout.hpp"

namespace fabmark::fabrication::testing {

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix)
      : dir_(std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] std::string path(const std::string& name) const { return (dir_ / name).string(); }
  [[nodiscard]] std::string dir() const { return dir_.string(); }

 private:
  std::filesystem::path dir_;
};

// Six markers of `size` mm on the paper's cone (radius 50, height 100), placed
// analytically: three at z = 20 and three at z = 40, 60 degrees apart in turn, the
// tangent up the cone's straight side. The surface there is r + z / 2 = 50, so the
// normal is (cos phi, sin phi, 1/2) / sqrt(1.25) and the side's curvature across
// is 0.894 / r. Well away from the rim and the apex: a layout nothing is wrong with.
inline markers::MarkerLayout cone_layout(double size = 12) {
  markers::MarkerLayout l;
  l.mesh = "cone";
  for (int i = 0; i < 6; ++i) {
    const double z = i < 3 ? 20 : 40, r = 50 * (1 - z / 100);
    const double phi = (i < 3 ? 0.0 : 60.0) * M_PI / 180 + (i % 3) * 2 * M_PI / 3;
    markers::MarkerPlacement m;
    m.centre = {r * std::cos(phi), r * std::sin(phi), z};
    m.normal = Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.5).normalized();
    m.tangent = Eigen::Vector3d(-0.5 * std::cos(phi), -0.5 * std::sin(phi), 1).normalized();
    m.size = size;
    l.markers.push_back(m);
  }
  l.compute_distances();
  return l;
}

// The paper's cone with cone_layout(12), exported into `dir` (full colour, naive,
// unless the caller changes the options).
inline ExportRequest cone_request(const std::string& dir) {
  ExportRequest rq;
  rq.mesh = geometry::make_cone();
  rq.object = "cone";
  rq.layout = cone_layout(12);
  rq.layout_name = "cone.yaml";
  rq.out_dir = dir;
  return rq;
}

// How far a colour is from the background towards the marker colour (0..1), on
// the channel where the two differ most.
inline double darkness_of(const std::array<std::uint8_t, 3>& rgb, const ExportOptions& o) {
  int best = 0;
  for (int c = 1; c < 3; ++c)
    if (std::abs(o.background_rgb[c] - o.marker_rgb[c]) > std::abs(o.background_rgb[best] - o.marker_rgb[best]))
      best = c;
  return (static_cast<double>(o.background_rgb[best]) - rgb[best]) /
         (static_cast<double>(o.background_rgb[best]) - o.marker_rgb[best]);
}

}  // namespace fabmark::fabrication::testing
