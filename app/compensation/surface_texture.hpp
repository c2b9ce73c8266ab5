// SPDX-License-Identifier: MIT
// What the user chose to see on the object: a texture defined on the model's own
// surface points (a solid texture, so any mesh takes it without texture
// coordinates) or an image mapped by the mesh's texture coordinates, and a
// Blinn-Phong highlight. The paper's section 4.4 offers five textures and a
// specular slider; these are they, made procedurally (brick wall, giraffe,
// cheetah, checker, uniform), with the rainbow of its evaluation.
//
// Every colour lies in [low, high] of the camera's full scale: a target outside
// what the projector can produce on the surface is one no compensation reaches.
// Plain numbers (trivially copyable) so a new choice can pass through a Mailbox to
// the frame path; an image is named by its TextureLibrary slot, not carried.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

namespace fabmark::compensation {

enum class Pattern : std::uint8_t { rainbow, brick, giraffe, cheetah, checker, uniform };
const char* to_string(Pattern p) noexcept;
std::optional<Pattern> parse_pattern(const std::string& name) noexcept;
// "rainbow, brick, giraffe, cheetah, checker, uniform": for messages.
const char* pattern_names() noexcept;

struct SurfaceTexture {
  Pattern pattern = Pattern::rainbow;
  // The object's extent along model z (the rainbow's bands run over it): set it
  // from the mesh's bounds (fit_to).
  float z_min = 0, z_max = 100;
  float height_turns = 0.5f;  // rainbow: hue turns from z_min to z_max
  float scale_mm = 12.f;      // the pattern's cell: brick height, checker square, patch and spot spacing
  float low = 0.12f, high = 0.55f;
  float uniform_rgb[3] = {0.45f, 0.40f, 0.32f};  // uniform: the colour, clamped into [low, high]
  // An image from the TextureLibrary the target is rendered with (its slot),
  // mapped by the mesh's corner UVs and placed into [low, high] like the
  // patterns; -1: the pattern above.
  std::int8_t image = -1;
  // Blinn-Phong highlight added to C, lit by the projector (the RGB camera is
  // coaxial with it, so the light is at the camera's centre): 0 = matte.
  float specular = 0.f;
  float shininess = 24.f;
  // Where the person looking at the object stands, in the rig frame (the IR-left
  // camera's, where poses are given), mm: the highlight is where that eye sees it.
  // Without one the eye is at the light (a highlight for a viewer at the projector).
  bool has_viewer = false;
  float viewer_mm[3] = {0.f, 0.f, 0.f};

  void place_viewer(const Eigen::Vector3f& rig_mm) noexcept {
    has_viewer = true;
    viewer_mm[0] = rig_mm.x();
    viewer_mm[1] = rig_mm.y();
    viewer_mm[2] = rig_mm.z();
  }

  // Where the mesh spans along z (model mm).
  void fit_to(float mesh_z_min, float mesh_z_max) noexcept {
    z_min = mesh_z_min;
    z_max = mesh_z_max;
  }
  [[nodiscard]] Eigen::Vector3f colour(const Eigen::Vector3f& point_model) const noexcept;
  // A colour given in [0, 1] (a pattern's, an image's texel) placed into [low, high].
  [[nodiscard]] Eigen::Vector3f in_range(const Eigen::Vector3f& unit) const noexcept {
    return Eigen::Vector3f::Constant(low) + (high - low) * unit.cwiseMax(0.f).cwiseMin(1.f);
  }
};

}  // namespace fabmark::compensation
