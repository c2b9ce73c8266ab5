// SPDX-License-Identifier: MIT
// `--texture NAME --specular K`: what the compensation shows on the object, the
// same words as fabmarkd's `texture:` and `specular:` keys.
#pragma once

#include <string>

#include "app/cli/args.hpp"
#include "app/compensation/surface_texture.hpp"

namespace fabmark::cli {

// A texture by name (compensation::pattern_names) and a highlight strength in
// [0, 1] (the share of full scale the Blinn-Phong peak adds).
inline Result<compensation::SurfaceTexture> make_texture(const std::string& name, double specular) {
  const auto pattern = compensation::parse_pattern(name);
  if (!pattern)
    return Status::error(ErrorCode::invalid_argument, "texture '%s': expected one of %s", name.c_str(),
                         compensation::pattern_names());
  if (!(specular >= 0 && specular <= 1))
    return Status::error(ErrorCode::invalid_argument, "specular %g: expected 0 (matte) to 1", specular);
  compensation::SurfaceTexture t;
  t.pattern = *pattern;
  t.specular = static_cast<float>(specular);
  return t;
}

inline Result<compensation::SurfaceTexture> texture_option(const Args& args) {
  auto specular = args.number("specular", 0, 0, 1);
  if (!specular) return specular.status();
  return make_texture(args.get("texture", "rainbow"), *specular);
}

}  // namespace fabmark::cli
