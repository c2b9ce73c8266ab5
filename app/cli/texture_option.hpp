// SPDX-License-Identifier: MIT
// `--texture NAME|FILE --specular K --viewer X,Y,Z`: what the compensation shows on
// the object, the same words as fabmarkd's `texture:`, `specular:` and `viewer:` keys.
#pragma once

#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "app/cli/args.hpp"
#include "app/compensation/surface_texture.hpp"
#include "app/compensation/texture_file.hpp"
#include "app/compensation/texture_library.hpp"

namespace fabmark::cli {

// The texture and the library for its images (holding the picture when one was
// named; empty for a pattern, so a control page can still load pictures into it
// and choose them live): the stage is given both (CompensationStageConfig::textures).
struct TextureChoice {
  compensation::SurfaceTexture texture;
  std::shared_ptr<compensation::TextureLibrary> library;
};

// "X,Y,Z" in mm (the rig frame: the IR-left camera's).
inline Result<Eigen::Vector3f> parse_viewer(const std::string& text) {
  Eigen::Vector3f v;
  const char* p = text.data();
  const char* const end = text.data() + text.size();
  for (int k = 0; k < 3; ++k) {
    double d = 0;
    const auto [next, ec] = std::from_chars(p, end, d);
    if (ec != std::errc() || !std::isfinite(d) || (k < 2 && (next == end || *next != ',')) || (k == 2 && next != end))
      return Status::error(ErrorCode::invalid_argument,
                           "viewer '%s': expected X,Y,Z in mm in the rig frame (the IR-left camera's), e.g. 0,-300,200",
                           text.c_str());
    v[k] = static_cast<float>(d);
    if (k < 2) p = next + 1;  // past the comma
  }
  return v;
}

// A texture by name (compensation::pattern_names) or an image file (.png, .jpg,
// .jpeg, or an .mtl / .obj whose material's map_Kd names it), a highlight
// strength in [0, 1] (the share of full scale the Blinn-Phong peak adds), and where
// the viewer stands (none: the highlight for an eye at the projector).
inline Result<TextureChoice> make_texture(const std::string& name, double specular,
                                          const std::optional<Eigen::Vector3f>& viewer = std::nullopt) {
  if (!(specular >= 0 && specular <= 1))
    return Status::error(ErrorCode::invalid_argument, "specular %g: expected 0 (matte) to 1", specular);
  TextureChoice c;
  c.library = std::make_shared<compensation::TextureLibrary>();
  if (compensation::names_texture_file(name)) {
    auto slot = c.library->load(name);
    if (!slot) return slot.status();
    c.texture.image = static_cast<std::int8_t>(*slot);
  } else {
    const auto pattern = compensation::parse_pattern(name);
    if (!pattern)
      return Status::error(
          ErrorCode::invalid_argument,
          "texture '%s': expected one of %s, or an image (.png, .jpg, .jpeg; .mtl or .obj with map_Kd)", name.c_str(),
          compensation::pattern_names());
    c.texture.pattern = *pattern;
  }
  c.texture.specular = static_cast<float>(specular);
  if (viewer) c.texture.place_viewer(*viewer);
  return c;
}

inline Result<TextureChoice> texture_option(const Args& args) {
  auto specular = args.number("specular", 0, 0, 1);
  if (!specular) return specular.status();
  std::optional<Eigen::Vector3f> viewer;
  if (args.has("viewer")) {
    auto v = parse_viewer(args.get("viewer", ""));
    if (!v) return v.status();
    viewer = *v;
  }
  return make_texture(args.get("texture", "rainbow"), *specular, viewer);
}

}  // namespace fabmark::cli
