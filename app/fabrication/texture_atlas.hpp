// SPDX-License-Identifier: MIT
// The texture atlas of a full-colour print: one chart per marker, baked at the
// print resolution, and one small background patch for the rest of the surface.
//
// A marker's chart is the triangles near it (within its printed reach, facing its
// way), mapped by projection onto the marker's tangent plane: the very map that
// defines the marker's appearance (markers/printed_marker.hpp), so a chart has no
// distortion where the marker is printed. Each texel is baked by finding the
// surface point it maps to (rasterising the chart's triangles) and asking the
// MarkerPaint there, supersampled 2 x 2. Charts sit in slots with a gutter of
// `gutter_texels` on every side; texels no triangle covers (the chart's border and
// the gutter) take the marker's appearance on its tangent plane, which is what the
// print continues into, so mipmap levels up to log2(gutter) never mix two charts. The surface beyond every
// marker's reach is uniform background, which needs no resolution: its triangles
// all map into one background patch.
#pragma once

#include <array>
#include <cstdint>

#include <opencv2/core.hpp>
#include <vector>

#include "app/fabrication/export_options.hpp"
#include "app/fabrication/marker_paint.hpp"
#include "app/geometry/mesh.hpp"
#include "platform/status.hpp"

namespace fabmark::fabrication {

struct Chart {
  int marker = -1;  // -1: the background patch
  cv::Rect texels;  // the baked area, without its gutter
};

struct TexturedMesh {
  geometry::TriangleMesh mesh;  // corner_uvs set, OBJ convention: u right, v up, [0, 1]
  cv::Mat darkness;             // CV_32F atlas: 0 background .. 1 marker colour
  std::vector<Chart> charts;
  std::vector<int> triangle_chart;  // index into charts per triangle
  double texels_per_mm = 0;
};

// The texture coordinates a file stores: one per vertex and chart (a vertex on a
// chart's border has one in each chart), and per triangle corner its index.
struct TextureCorners {
  std::vector<Eigen::Vector2f> uvs;
  std::vector<std::array<std::uint32_t, 3>> face_uv;
};
TextureCorners texture_corners(const TexturedMesh& textured);

// The largest atlas side accepted (a 16k texture is what slicers and GPUs take).
constexpr int kMaxAtlasSide = 16384;

Result<TexturedMesh> bake_atlas(geometry::TriangleMesh mesh, const MarkerPaint& paint, const ExportOptions& options);

// The atlas in colour: OpenCV's BGR, 8 bits.
cv::Mat atlas_colours(const cv::Mat& darkness, const ExportOptions& options);

}  // namespace fabmark::fabrication
