// SPDX-License-Identifier: MIT
// A printable file read back as the virtual rig's object: the surface's
// reflectance comes from the file's own colours (what a printer would lay down)
// instead of the layout's analytic markers, so an exported object can be rendered
// and tracked before it is printed (fabmark export's files, app/fabrication/).
//
//   textured       a mesh with texture coordinates and its image: the OBJ + MTL +
//                  PNG atlas. Each pixel samples the image trilinearly
//                  (compensation/mip_pyramid.hpp) at its footprint, the UV
//                  distance to its neighbouring pixel, so a ring's edge is
//                  area-averaged as a sensor integrates it.
//   vertex colour  a mesh with per-vertex colours (the PLY, refined under the
//                  markers): the colour interpolated over each triangle at 3 x 3
//                  points of the pixel's footprint.
//   inlaid         the dual-extrusion pair (NAME_white.stl + NAME_inlays.stl): the
//                  grey inlays seen through the white cover (inlaid_print.hpp),
//                  in each band with that band's reflectance and scattering.
//
// For the first two, reflectance is the colour's mean channel over 255, in both bands: the virtual
// rig's naive marker is 77/255 in IR and visible alike (markers/marker_geometry.hpp),
// and the export prints that very byte. The file's colours are taken as printed
// exactly; the world's printer model (rig::VirtualWorld::print) is not applied.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "app/compensation/mip_pyramid.hpp"
#include "app/compensation/triangle_uvs.hpp"
#include "app/geometry/mesh.hpp"
#include "app/render/surface_buffer.hpp"
#include "app/sim/inlaid_print.hpp"
#include "platform/status.hpp"

namespace fabmark::sim {

class PrintedSurface {
 public:
  // `image`: 8- or 16-bit, 1, 3 or 4 channels; `name` is for messages.
  static Result<PrintedSurface> textured(const geometry::TriangleMesh& mesh, const cv::Mat& image,
                                         const std::string& name);
  static Result<PrintedSurface> vertex_coloured(const geometry::TriangleMesh& mesh, const std::string& name);
  // Renders of the outer surface `print` was made from are painted by it.
  static PrintedSurface inlaid(std::shared_ptr<const InlaidPrint> print);

  // Sets albedo_ir and albedo_visible of every covered pixel of `view`, a
  // rendering of the same mesh.
  void paint(render::SurfaceBuffer& view) const;

 private:
  PrintedSurface() = default;
  [[nodiscard]] float reflectance(const render::SurfaceBuffer& view, std::size_t i) const noexcept;

  std::shared_ptr<const compensation::MipPyramid> image_;  // textured
  compensation::TriangleUvs uvs_;                          // textured: the mesh's; vertex colour: barycentric
  std::vector<std::array<float, 3>> corner_grey_;          // vertex colour: per triangle corner, 0..1
  std::shared_ptr<const InlaidPrint> inlaid_;              // inlaid
};

// A printable file as the virtual rig's object: an OBJ whose material names an
// image (map_Kd), a PLY with vertex colours, or the white STL of a dual-extrusion
// pair. The mesh is the file's (the pair's: the white body's outer surface).
struct PrintedObject {
  geometry::TriangleMesh mesh;
  std::shared_ptr<const PrintedSurface> surface;
};
Result<PrintedObject> read_printed_object(const std::string& path);

}  // namespace fabmark::sim
