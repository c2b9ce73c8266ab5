// SPDX-License-Identifier: MIT
// What the user chose to see on the object: a texture defined on the model's own
// surface points (a solid texture, so any mesh takes it without texture
// coordinates) and a Blinn-Phong highlight. The paper's section 4.4 offers five
// textures and a specular slider; these are they, made procedurally (brick wall,
// giraffe, cheetah, checker, uniform), with the rainbow of its evaluation.
//
// Every colour lies in [low, high] of the camera's full scale: a target outside
// what the projector can produce on the surface is one no compensation reaches.
// Plain numbers (trivially copyable) so a new choice can pass through a Mailbox to
// the frame path.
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
  // Blinn-Phong highlight added to C for a light at the camera: 0 = matte.
  float specular = 0.f;
  float shininess = 24.f;

  // Where the mesh spans along z (model mm).
  void fit_to(float mesh_z_min, float mesh_z_max) noexcept {
    z_min = mesh_z_min;
    z_max = mesh_z_max;
  }
  [[nodiscard]] Eigen::Vector3f colour(const Eigen::Vector3f& point_model) const noexcept;
};

}  // namespace fabmark::compensation
