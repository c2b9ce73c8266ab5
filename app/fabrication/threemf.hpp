// SPDX-License-Identifier: MIT
// 3MF packages (3MF Core Specification 1.2; Materials and Properties Extension
// 1.2 for textures), written as XML parts in a stored zip (zip_writer.hpp):
//   [Content_Types].xml, _rels/.rels -> 3D/3dmodel.model,
//   textured: 3D/Textures/atlas.png and 3D/_rels/3dmodel.model.rels (its
//   relationship). Units: millimetre.
// Why not lib3mf: Debian 12 packages lib3mf 1.8.1, whose API (the 1.x C/COM
// interface) predates the 2.x one the 3MF Consortium documents; writing the few
// parts we need is shorter than binding it, and the tests read the package back
// part by part.
#pragma once

#include <span>
#include <string>

#include "app/fabrication/export_options.hpp"
#include "app/fabrication/texture_atlas.hpp"
#include "app/geometry/mesh.hpp"
#include "platform/status.hpp"

namespace fabmark::fabrication {

struct ThreeMfBody {
  std::string name;
  const geometry::TriangleMesh* mesh = nullptr;
  Rgb colour{};  // its base material's display colour
};

// One object per body, all in one build, each of its own base material (one
// basematerials group): what a dual-extrusion slicer maps to two filaments.
Result<std::string> encode_3mf_bodies(std::span<const ThreeMfBody> bodies);

// One object whose triangles carry texture coordinates into `atlas_png`
// (texture2d + texture2dgroup).
Result<std::string> encode_3mf_textured(const TexturedMesh& textured, const std::string& atlas_png,
                                        const std::string& name);

}  // namespace fabmark::fabrication
