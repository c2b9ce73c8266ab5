// SPDX-License-Identifier: MIT
// Which picture a `--texture FILE` names: an image itself (.png, .jpg, .jpeg), or
// the diffuse map (map_Kd) of a material in an MTL file, or of the material an OBJ
// file uses (its first usemtl, looked up in its mtllib files). Paths inside MTL
// and OBJ files are relative to the file that names them, as OBJ exporters write them.
#pragma once

#include <string>

#include "platform/status.hpp"

namespace fabmark::compensation {

// True when `name` is a file name a texture can come from (by extension), rather
// than a procedural pattern's name.
[[nodiscard]] bool names_texture_file(const std::string& name) noexcept;

// The image file `path` stands for; the error names the file and what it lacks.
Result<std::string> texture_image_path(const std::string& path);

}  // namespace fabmark::compensation
