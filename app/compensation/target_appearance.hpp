// SPDX-License-Identifier: MIT
// The compensation's per-frame inputs from the model at the estimated pose, in the
// RGB camera's view: the target appearance C (the chosen texture rendered on the
// model, paper section 4.3 uses a rainbow), the distance d(t) of eq. (5), and the
// surface key telling the compensator which surface point each pixel sees.
// Works from a per-pixel model view (a rasteriser's G-buffer) so the texture is a
// function of the model-frame surface point and follows the object.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>

#include "app/compensation/column_span.hpp"
#include "app/compensation/surface_texture.hpp"
#include "app/compensation/texture_library.hpp"
#include "app/compensation/triangle_uvs.hpp"
#include "app/geometry/camera_model.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "platform/status.hpp"

namespace fabmark::compensation {

// The rasterised model seen by the RGB camera, row-major, camera size.
struct ModelView {
  int width = 0;
  int height = 0;
  std::span<const std::int32_t> triangle;  // -1 = no surface
  std::span<const float> distance_mm;      // along the ray from the optical centre
  std::span<const Eigen::Vector3f> point_model;
  std::span<const Eigen::Vector3f> normal_cam;
  // Optional: each pixel's unit ray (the rasteriser's own, render::SurfaceRenderer::
  // rays()). Without it the highlight undistorts a ray per surface pixel per frame.
  std::span<const Eigen::Vector3f> rays = {};
  // Optional: a rectangle holding every pixel with a surface (the rasteriser's
  // render::SurfaceBuffer roi); empty: not known, the whole image is read.
  cv::Rect cover = {};
};

struct SurfaceKeying {
  Eigen::Vector3f origin = Eigen::Vector3f::Constant(-256.f);  // model frame, mm
  float voxel_mm = 0.5f;     // about a camera pixel's footprint at the working distance
  std::uint32_t object = 0;  // several objects: which (0-3), in the keys' top bits (surface_key)
};

// What the target needs beyond the model view for an image texture (the images
// and the mesh's texture coordinates, indexed by the view's triangle ids) and for
// a placed viewer (SurfaceTexture::viewer_mm is in the rig frame).
struct TargetSources {
  const TextureLibrary* images = nullptr;
  const TriangleUvs* uvs = nullptr;
  geometry::RigidTransform camera_from_rig;  // the rig frame to the view's camera
};

// Fills target (CV_8UC3 RGB), distance (CV_32F, +inf where no surface) and key
// (CV_32S, 0 where no surface); the outputs are (re)allocated only if their size
// or type is wrong, so a caller keeping them allocates once. An image texture
// (texture.image >= 0) is sampled trilinearly at each pixel's UV, at the level of
// detail of the pixel's footprint in UV (its neighbours' points through its own
// triangle's map); it needs `sources` with that slot filled and the mesh's UVs.
Status render_target(const ModelView& view, const geometry::PinholeCamera& camera, const SurfaceTexture& texture,
                     const SurfaceKeying& keying, cv::Mat& target, cv::Mat& distance_mm, cv::Mat& keys,
                     const TargetSources& sources = {}, cv::Rect* written = nullptr);
// `written`, when given, is where the outputs may hold surface from the last call
// on the same outputs (empty at first): with view.cover known, only the rectangle
// holding both is written (the rest is background already), and *written becomes
// view.cover. The appliance's frame path renders a small object in a large image.

// The projector-frame rectangle that can receive light on the object: the bounds of
// the camera pixels with a surface, mapped through the pixel map (compensator roi).
cv::Rect surface_roi(const cv::Mat& distance_mm, std::span<const std::int32_t> projector_of_camera, int projector_width,
                     int margin = 2) noexcept;

// The same, and per projector row (rows.size() = the projector's height) the hull of
// the columns that can receive light, widened by `margin` in both directions like
// the rectangle: CompensationFrame::rows, so the step need not look for them.
cv::Rect surface_roi(const cv::Mat& distance_mm, std::span<const std::int32_t> projector_of_camera, int projector_width,
                     std::span<ColumnSpan> rows, int margin = 2, cv::Rect scan = {}) noexcept;
// `scan`, when not empty, is the camera rectangle outside which distance_mm is known
// to hold no surface (ModelView::cover): only it is read.

}  // namespace fabmark::compensation
