// SPDX-License-Identifier: MIT
// Wavefront OBJ with its material: `v` per vertex, `vt` per distinct (vertex,
// chart) corner, faces `f v/vt`, one material whose diffuse map (map_Kd) is the
// atlas PNG. Texture coordinates follow OBJ: origin at the image's bottom left.
#pragma once

#include <string>

#include "app/fabrication/texture_atlas.hpp"

namespace fabmark::fabrication {

// `mtl_name` and `png_name` are file names beside the OBJ.
std::string encode_textured_obj(const TexturedMesh& textured, const std::string& mtl_name);
std::string encode_mtl(const std::string& png_name);

}  // namespace fabmark::fabrication
