// SPDX-License-Identifier: MIT
// Texture coordinates: the cone's unwrap (so a picture can be shown on the paper's
// cone) and PLY files that carry them per vertex under their several names.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "app/geometry/mesh_io.hpp"
#include "app/geometry/primitives.hpp"

namespace fabmark::geometry {
namespace {

// The side: n triangles (k, k + 1, apex), then the base fan. Two side triangles
// that share a ring vertex give it the same UV, except across the seam (vertex 0,
// u = 1 on the last triangle, 0 on the first); every UV lies in [0, 1]; the base
// is the disc inscribed in the image and agrees wherever two base triangles meet.
TEST(MeshUv, TheConesUvsAreContinuousExceptAtTheSeam) {
  const int n = 96;
  const TriangleMesh cone = make_cone(50, 100, n);
  ASSERT_TRUE(cone.validate().is_ok());
  ASSERT_EQ(cone.corner_uvs.size(), cone.triangles.size());
  ASSERT_EQ(cone.triangles.size(), static_cast<std::size_t>(2 * n));
  for (const auto& corners : cone.corner_uvs)
    for (const auto& uv : corners) {
      EXPECT_GE(uv.x(), 0.f);
      EXPECT_LE(uv.x(), 1.f);
      EXPECT_GE(uv.y(), 0.f);
      EXPECT_LE(uv.y(), 1.f);
    }
  int seams = 0;
  for (int k = 0; k < n; ++k) {
    const auto& here = cone.corner_uvs[static_cast<std::size_t>(k)];
    const auto& next = cone.corner_uvs[static_cast<std::size_t>((k + 1) % n)];
    // v is z / height: 0 on the ring, 1 at the apex.
    EXPECT_EQ(here[0].y(), 0.f);
    EXPECT_EQ(here[2].y(), 1.f);
    // u goes once round with the angle of the ring vertex.
    const Eigen::Vector3f& p = cone.vertices[cone.triangles[static_cast<std::size_t>(k)][0]];
    double angle = std::atan2(p.y(), p.x()) / (2 * M_PI);
    if (angle < 0) angle += 1;
    EXPECT_NEAR(here[0].x(), angle, 1e-6) << k;
    // The shared ring vertex (k + 1): corner 1 here, corner 0 of the next triangle.
    if (here[1] == next[0]) continue;
    ++seams;
    EXPECT_EQ(k, n - 1);
    EXPECT_EQ(here[1], Eigen::Vector2f(1, 0));
    EXPECT_EQ(next[0], Eigen::Vector2f(0, 0));
  }
  EXPECT_EQ(seams, 1);
  // The base: centre (0.5, 0.5), ring on the inscribed circle, neighbours agree.
  for (int k = 0; k < n; ++k) {
    const auto t = static_cast<std::size_t>(n + k);
    const auto& tri = cone.triangles[t];
    const auto& uv = cone.corner_uvs[t];
    EXPECT_EQ(uv[0], Eigen::Vector2f(0.5f, 0.5f));
    for (int c = 1; c < 3; ++c) {
      const Eigen::Vector3f& p = cone.vertices[tri[static_cast<std::size_t>(c)]];
      EXPECT_NEAR((uv[static_cast<std::size_t>(c)] - Eigen::Vector2f(0.5f, 0.5f)).norm(), 0.5f, 1e-6);
      EXPECT_NEAR(uv[static_cast<std::size_t>(c)].x(), 0.5f - p.x() / 100.f, 1e-6);
      EXPECT_NEAR(uv[static_cast<std::size_t>(c)].y(), 0.5f + p.y() / 100.f, 1e-6);
    }
  }
}

TEST(MeshUv, PlyTextureCoordinatesPerVertexAreRead) {
  for (const char* names : {"s t", "u v", "texture_u texture_v", "texture_s texture_t"}) {
    const std::string n(names);
    const std::string su = n.substr(0, n.find(' ')), sv = n.substr(n.find(' ') + 1);
    const std::string ply =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nproperty float " +
        su + "\nproperty float " + sv +
        "\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0.25 0.75\n4 0 1 2 3\n";
    const auto mesh = parse_ply(ply, "quad.ply");
    ASSERT_TRUE(mesh.is_ok()) << names << ": " << mesh.status().c_str();
    ASSERT_EQ(mesh->corner_uvs.size(), 2u) << names;  // the quad split into two triangles
    EXPECT_EQ(mesh->corner_uvs[0][1], Eigen::Vector2f(1, 0)) << names;
    EXPECT_EQ(mesh->corner_uvs[1][2], Eigen::Vector2f(0.25f, 0.75f)) << names;
  }
  // Without them: none; a non-finite one is refused naming the vertex.
  const std::string bare =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_TRUE(parse_ply(bare, "bare.ply")->corner_uvs.empty());
  const std::string nan_uv =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float s\nproperty float t\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 0 0\n1 0 0 nan 0\n0 1 0 0 1\n3 0 1 2\n";
  const auto refused = parse_ply(nan_uv, "nan.ply");
  ASSERT_FALSE(refused.is_ok());
  EXPECT_NE(refused.status().message().find("nan.ply: vertex 1"), std::string_view::npos) << refused.status().c_str();
}

}  // namespace
}  // namespace fabmark::geometry
