// SPDX-License-Identifier: MIT
// The fast validity model's precomputed geometry: for every candidate site and
// viewpoint, the smallest marker (mm) both IR cameras could detect there, or
// "never". It is what makes a fitness evaluation a few table reads per gene.
//
// Per camera, a marker at a site is seen when
//   - its centre projects into the image at least `margin_px` from the border,
//   - it faces the camera: the angle between its normal and the ray to the camera
//     is under `max_tilt_rad` (a ring seen flatter is too thin an ellipse for the
//     detector's ellipse and hole tests, detector.hpp),
//   - nothing of the mesh lies on the ray from the camera centre to its centre
//     (a BVH occlusion ray; the equivalent of the z-buffer test the renderer does,
//     without rendering), and
//   - it is large enough: the ring's apparent outer diameter s f / z at least
//     `min_diameter_px`, and its apparent minor axis s f cos(tilt) / z at least
//     `min_minor_px`. These two give the smallest size s at which it is detected.
// The defaults come from `fabmark eval placement --detections --sweep` (bunny,
// cone, random layouts, 150 viewpoints): the detector finds 100% of the rings
// tilted under 20 degrees, 90% at 40-45, 56% at 60-65, 10% at 70-75; by the
// ring's minor axis, 19% at 9-12 px, 43% at 12-15, 79% at 18-21, 97% above 27.
// The thresholds are the sweep's best agreement with the faithful check; the
// soft fall-off between them is where the two disagree.
// The table holds max(s_left, s_right) in units of `size_unit_mm` (rounded up), or
// kNever; a gene of size s is visible at a viewpoint when s >= that.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "app/geometry/bvh.hpp"
#include "app/geometry/mesh.hpp"
#include "app/geometry/stereo.hpp"
#include "app/placement/candidate_sites.hpp"
#include "app/placement/viewpoints.hpp"

namespace fabmark::placement {

struct DetectabilityConfig {
  double margin_px = 16;
  double max_tilt_rad = 1.134;  // 65 degrees
  double min_diameter_px = 16;
  double min_minor_px = 12;
  // "Surely detected" (robust fitness, genome.hpp): the detector found 95% of the
  // rings with a minor axis over 24 px and 86% of those tilted under 45 degrees.
  double sure_max_tilt_rad = 0.785;  // 45 degrees
  double sure_min_minor_px = 24;
};

// How one camera sees one marker site (the geometry the table is made of).
struct MarkerView {
  bool in_image = false;  // the centre projects `margin_px` inside the border
  bool facing = false;    // tilt under 90 degrees
  bool occluded = false;  // the mesh lies on the ray from the camera to the centre
  double tilt_rad = 0;    // between the marker normal and the ray to the camera
  double depth_mm = 0;
  double focal_px = 0;
  Eigen::Vector2d px = Eigen::Vector2d::Zero();
};
MarkerView view_marker(const geometry::PinholeCamera& camera, const geometry::RigidTransform& model_to_camera,
                       const markers::MarkerPlacement& marker, const geometry::Bvh& bvh, double margin_px);
// The smallest detectable size for a view (mm), or a negative number if none is;
// `sure`: with the surely-detected thresholds.
double min_detectable_size(const MarkerView& view, const DetectabilityConfig& config, bool sure = false);

class VisibilityTable {
 public:
  static constexpr std::uint8_t kNever = 255;

  VisibilityTable(const geometry::TriangleMesh& mesh, const CandidateSites& sites, std::span<const Viewpoint> views,
                  const geometry::StereoPair& pair, const DetectabilityConfig& config, int threads);

  [[nodiscard]] std::size_t sites() const noexcept { return sites_; }
  [[nodiscard]] std::size_t viewpoints() const noexcept { return views_; }
  [[nodiscard]] double size_unit_mm() const noexcept { return unit_; }
  // The smallest detectable size per viewpoint for one site (viewpoints() entries).
  [[nodiscard]] const std::uint8_t* row(std::size_t site) const noexcept { return table_.data() + site * views_; }
  // The same for "surely detected" (DetectabilityConfig::sure_*).
  [[nodiscard]] const std::uint8_t* sure_row(std::size_t site) const noexcept { return sure_.data() + site * views_; }
  // A gene size in table units (a marker of this size is visible where row <= it).
  [[nodiscard]] std::uint8_t code(double size_mm) const noexcept;

 private:
  std::size_t sites_ = 0, views_ = 0;
  double unit_ = 0.1;
  std::vector<std::uint8_t> table_;  // [site][viewpoint]
  std::vector<std::uint8_t> sure_;   // [site][viewpoint]
};

}  // namespace fabmark::placement
