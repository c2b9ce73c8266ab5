// SPDX-License-Identifier: MIT
// Renders a SurfaceBuffer: what one (distorted) camera sees of a SceneObject at a
// pose. Triangles are z-buffered in an ideal pinhole raster that covers the
// undistorted image; each real pixel then looks up its triangle through the lens
// model and intersects its exact ray with that triangle's plane, so surface points
// carry the full distortion without ray-casting every pixel. Marker albedo is
// supersampled (3 x 3 per pixel, through the local pixel-to-surface Jacobian) so
// marker edges are area-averaged as a real sensor integrates them.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "app/render/scene_object.hpp"
#include "app/render/surface_buffer.hpp"

namespace fabmark::render {

// What the markers' albedo is rendered for: a simulated camera integrates both
// bands over each pixel (3 x 3 samples); the appliance's compensation needs only
// the visible band as A(0)'s prior, and 2 x 2 samples area-average its edges well
// enough for a first estimate the loop then learns over (a quarter of the work of
// both bands at 3 x 3, on the frame path).
struct MarkerShading {
  bool infrared = true;  // SurfaceBuffer::albedo_ir; else left at 1
  int supersample = 3;   // samples per pixel side
  bool visible = true;   // SurfaceBuffer::albedo_visible; else left at 1 (an IR camera's view)
};

class SurfaceRenderer {
 public:
  explicit SurfaceRenderer(const geometry::PinholeCamera& camera, MarkerShading shading = {});

  // All buffers are sized here and in the constructor; render() allocates only
  // if the mesh grew since the last call.
  void render(const SceneObject& object, const geometry::RigidTransform& model_to_camera, SurfaceBuffer& out);

  [[nodiscard]] const geometry::PinholeCamera& camera() const noexcept { return camera_; }
  // Unit ray of pixel i (row-major) in the camera frame.
  [[nodiscard]] const Eigen::Vector3f& ray(std::size_t i) const noexcept { return rays_[i]; }
  [[nodiscard]] std::span<const Eigen::Vector3f> rays() const noexcept { return rays_; }

 private:
  void rasterize(const SceneObject& object, const geometry::RigidTransform& model_to_camera);
  // The markers' albedo at p from one sample, when every supersample within
  // reach_mm of p would read the same; false when they may differ.
  bool single_sample(const SceneObject& object, std::span<const std::uint32_t> near, const Eigen::Vector3f& p,
                     float reach_mm, float& ir, float& vis) const noexcept;
  void shade_markers(const SceneObject& object, const geometry::RigidTransform& model_to_camera,
                     SurfaceBuffer& out) const;

  geometry::PinholeCamera camera_;
  MarkerShading shading_;
  std::vector<Eigen::Vector3f> rays_;  // per real pixel
  // The widest angle between a pixel's ray and its right or lower neighbour's
  // (radians; NaN rays left out): bounds a pixel's footprint on a surface.
  float ray_step_ = 0;
  std::vector<std::int32_t> ideal_index_;  // per real pixel: index into the ideal raster, -1 outside
  int ideal_w_ = 0, ideal_h_ = 0;
  double ideal_x0_ = 0, ideal_y0_ = 0;  // ideal raster origin in ideal pixel coordinates
  // For each real row (column), the range of ideal rows (columns) its pixels map to:
  // a real pixel can see the object only if both ranges meet the rasterised area.
  std::vector<int> row_ideal_min_, row_ideal_max_, col_ideal_min_, col_ideal_max_;
  int dirty_x0_ = 0, dirty_y0_ = 0, dirty_x1_ = -1, dirty_y1_ = -1;  // ideal raster area written last
  std::vector<float> zbuffer_;                                       // 1/z per ideal pixel (larger = nearer)
  std::vector<std::int32_t> ideal_triangle_;
  std::vector<Eigen::Vector3f> cam_vertices_;
};

}  // namespace fabmark::render
