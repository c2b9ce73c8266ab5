// SPDX-License-Identifier: MIT
// A hand in the way (the paper's section 5 names occlusion as a limit): a capsule,
// a segment swept by a sphere, the shape of a forearm or a finger held between the
// rig and the object, sweeping to and fro. It is drawn into each camera's G-buffer
// where it is nearer than the object (render::kOccluderTriangle), so the IR
// cameras lose the markers behind it and see skin instead, and the RGB camera
// sees the projector's light fall on it.
//
// Skin's reflectance (Anderson and Parrish, "The optics of human skin", J. Invest.
// Dermatol. 77(1), 1981, fair skin, read from their spectra): about 0.6 at the
// IR strobe's 850 nm, and rising through the visible band, about 0.55 / 0.40 /
// 0.30 in the red, green and blue cameras' bands. Not modelled: the shadows it
// casts from the IR sources and the projector (the projector's lies exactly behind
// it as the coaxial RGB camera sees it), and its own motion blur.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "app/geometry/mesh.hpp"
#include "app/geometry/rigid_transform.hpp"
#include "app/render/surface_buffer.hpp"
#include "app/render/surface_renderer.hpp"

namespace fabmark::sim {

struct Capsule {
  Eigen::Vector3f a = Eigen::Vector3f::Zero(), b = Eigen::Vector3f::Zero();  // the axis's ends, mm
  float radius = 0;
  // Distance along the unit ray from `origin` to the first hit in front of it.
  [[nodiscard]] std::optional<float> intersect(const Eigen::Vector3f& origin,
                                               const Eigen::Vector3f& direction) const noexcept;
  // Unit outward normal at a point on the surface.
  [[nodiscard]] Eigen::Vector3f normal_at(const Eigen::Vector3f& p) const noexcept;
};

struct Occluder {
  Eigen::Vector3d from_left = Eigen::Vector3d::Zero(), to_left = Eigen::Vector3d::Zero();  // at t = 0, IR-left, mm
  double radius_mm = 18;
  Eigen::Vector3d sweep_mm = Eigen::Vector3d::Zero();  // sinusoidal offset's amplitude per axis
  double period_s = 4;
  float albedo_ir = 0.6f;
  Eigen::Vector3f albedo_rgb{0.55f, 0.40f, 0.30f};

  // The capsule at time t, in the frame `camera_from_left` maps IR-left into.
  [[nodiscard]] Capsule at(double t_s, const geometry::RigidTransform& camera_from_left) const noexcept;
};

// A forearm reaching down in front of the object (mesh at `pose`, model -> IR-left):
// upright, `gap_mm` nearer the cameras than the object's centre, its tip 0.3
// half-widths below that centre, sweeping 1.2 half-widths to each side every
// 4 s (the half-width: half the mesh's bounding diagonal plus the radius), so it
// crosses the whole object and leaves it clear at each end of its sweep.
Occluder sweeping_forearm(const geometry::TriangleMesh& mesh, const geometry::RigidTransform& pose, double radius_mm,
                          double gap_mm);

// Draws `capsule` (camera frame) into `view`, a rendering by `renderer`, where it
// is nearer than what the pixel saw: triangle = render::kOccluderTriangle, depth,
// distance, normal, cos_incidence and both albedos (the visible one the mean of
// albedo_rgb: RgbCapture takes the colour); point_model is the camera-frame point.
// The region of interest grows to hold it. Returns the pixels it covers.
int draw_occluder(const Capsule& capsule, const Occluder& occluder, const render::SurfaceRenderer& renderer,
                  render::SurfaceBuffer& view);

}  // namespace fabmark::sim
