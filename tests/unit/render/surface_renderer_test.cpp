// SPDX-License-Identifier: MIT
// The rasteriser against a brute-force ray cast of the same mesh, and the
// compensation target's and surface rectangle's restriction to the object's area
// against the same computed over the whole image.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "app/compensation/target_appearance.hpp"
#include "app/geometry/primitives.hpp"
#include "app/render/scene_object.hpp"
#include "app/render/surface_renderer.hpp"
#include "app/sim/default_scene.hpp"

namespace fabmark::render {
namespace {

geometry::PinholeCamera test_camera() {
  geometry::PinholeCamera c;
  c.fx = c.fy = 1800;  // the virtual rig's cameras: 0.28 mm a pixel at 500 mm
  c.cx = 639.5;
  c.cy = 479.5;
  c.distortion.k1 = -0.08;
  c.distortion.k2 = 0.04;
  return c;
}

geometry::RigidTransform cone_at(double tilt_deg, double x_mm) {
  geometry::RigidTransform t;
  t.R = Eigen::AngleAxisd(tilt_deg * M_PI / 180, Eigen::Vector3d(1, 0.3, 0).normalized()).toRotationMatrix();
  t.t = Eigen::Vector3d(x_mm, 10, 500);
  return t;
}

// Nearest hit of a ray from the origin among all triangles (Moeller-Trumbore), +inf if none.
float ray_cast(const std::vector<Eigen::Vector3f>& cam_vertices, const geometry::TriangleMesh& mesh,
               const Eigen::Vector3f& d) {
  float best = std::numeric_limits<float>::infinity();
  for (const auto& tri : mesh.triangles) {
    const Eigen::Vector3f a = cam_vertices[tri[0]], e1 = cam_vertices[tri[1]] - a, e2 = cam_vertices[tri[2]] - a;
    const Eigen::Vector3f p = d.cross(e2);
    const float det = e1.dot(p);
    if (std::abs(det) < 1e-9f) continue;
    const Eigen::Vector3f s = -a;
    const float u = s.dot(p) / det;
    const Eigen::Vector3f q = s.cross(e1);
    const float v = d.dot(q) / det;
    const float t = e2.dot(q) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && t > 0) best = std::min(best, t);
  }
  return best;
}

// Every pixel whose ray meets the cone away from its silhouette is covered, at the
// distance the ray cast finds. The rasteriser's per-row column bounds must not
// drop a pixel that the triangle covers. The distance is the ray's intersection
// with the plane of the triangle the pixel's nearest ideal-raster sample found,
// which next to a triangle's edge may be its neighbour's: on the 96-facet cone
// (radius 50 mm) the two planes part by at most a facet's sagitta,
// 50 (1 - cos(pi / 96)) = 0.027 mm, and 0.03 mm bounds it along the normal: along
// the ray, 0.03 / cos(incidence). Grazing pixels (cos < 0.2) are left out: there
// the neighbour's plane can be met far along the ray.
TEST(SurfaceRenderer, CoversWhatARayCastHitsAtTheSameDistance) {
  const geometry::TriangleMesh cone = geometry::make_cone(50, 100, 96);
  const SceneObject object(cone, {}, markers::Appearance::naive);
  const geometry::PinholeCamera camera = test_camera();
  SurfaceRenderer renderer(camera);
  SurfaceBuffer out;
  for (const auto& pose : {cone_at(100, 0), cone_at(30, -40), cone_at(170, 60)}) {
    renderer.render(object, pose, out);
    std::vector<Eigen::Vector3f> cam(object.mesh().vertices.size());
    for (std::size_t i = 0; i < cam.size(); ++i)
      cam[i] = (pose.R.cast<float>() * object.mesh().vertices[i] + pose.t.cast<float>());
    int checked = 0, covered = 0;
    for (int y = 1; y + 1 < camera.height; y += 3) {
      for (int x = 1; x + 1 < camera.width; x += 3) {
        const std::size_t i = static_cast<std::size_t>(y) * camera.width + x;
        const float hit = ray_cast(cam, object.mesh(), renderer.ray(i));
        // Pixels with a neighbour off the object are the silhouette, where the
        // rasteriser's pixel centres and the ray's exact edge may part.
        bool interior = std::isfinite(hit);
        for (int dy = -1; dy <= 1 && interior; ++dy)
          for (int dx = -1; dx <= 1 && interior; ++dx)
            interior = std::isfinite(ray_cast(cam, object.mesh(), renderer.ray(i + dy * camera.width + dx)));
        if (!interior) continue;
        ++checked;
        ASSERT_GE(out.triangle[i], 0) << "x " << x << " y " << y;
        ++covered;
        if (out.cos_incidence[i] >= 0.2f) {
          EXPECT_NEAR(out.distance[i], hit, 0.03f / out.cos_incidence[i]) << "x " << x << " y " << y;
        }
      }
    }
    EXPECT_GT(checked, 1000);  // the cone fills a good part of the view at 500 mm
    EXPECT_EQ(covered, checked);
  }
}

// An IR camera's view shades the IR band alone: the IR albedo of a view of both
// bands, and the visible albedo left at the paper's 1.
TEST(SurfaceRenderer, AnInfraredOnlyViewShadesTheInfraredBandAlone) {
  const geometry::TriangleMesh cone = geometry::make_cone(50, 100, 96);
  const SceneObject object(cone, sim::cone_test_layout(cone), markers::Appearance::covering);
  const geometry::PinholeCamera camera = test_camera();
  SurfaceRenderer both(camera, MarkerShading{true, 3, true}), infrared(camera, MarkerShading{true, 3, false});
  SurfaceBuffer a, b;
  both.render(object, cone_at(100, 0), a);
  infrared.render(object, cone_at(100, 0), b);
  int marked = 0;
  for (std::size_t i = 0; i < a.albedo_ir.size(); ++i) {
    if (!a.covered(i)) continue;
    // The same IR albedo, up to where one view takes a single sample and the other
    // supersamples (the visible band not flat there): 2 kFlatTolerance.
    ASSERT_NEAR(a.albedo_ir[i], b.albedo_ir[i], 2 * markers::MarkerTexture::kFlatTolerance) << i;
    EXPECT_EQ(b.albedo_visible[i], 1.f) << i;
    marked += a.albedo_ir[i] < 0.9f ? 1 : 0;
  }
  EXPECT_GT(marked, 100);  // the view shows markers
}

// The target restricted to where the object is (and was) is the target computed
// over the whole image, byte for byte, as the object moves; so is the surface
// rectangle and its rows when only the object's area is scanned.
TEST(RenderTarget, RestrictedToTheObjectItIsTheWholeImagesTarget) {
  const geometry::TriangleMesh cone = geometry::make_cone(50, 100, 96);
  const SceneObject object(cone, sim::cone_test_layout(cone), markers::Appearance::naive);
  const geometry::PinholeCamera camera = test_camera();
  SurfaceRenderer renderer(camera, MarkerShading{false, 2});
  SurfaceBuffer view;
  view.resize(camera.width, camera.height);
  compensation::SurfaceTexture texture;
  texture.fit_to(0, 100);
  const compensation::SurfaceKeying keying;
  cv::Mat kept_target, kept_distance, kept_keys;
  cv::Rect written;
  // A projector map of the camera: each camera pixel to the projector pixel at
  // half its coordinates (any map will do; this one folds 4 pixels into 1).
  const int pw = camera.width / 2, ph = camera.height / 2;
  std::vector<std::int32_t> projector_of_camera(static_cast<std::size_t>(camera.width) * camera.height);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x)
      projector_of_camera[static_cast<std::size_t>(y) * camera.width + x] = (y / 2) * pw + x / 2;
  int poses = 0;
  for (double x = -120; x <= 120; x += 40) {
    renderer.render(object, cone_at(60 + x / 4, x), view);
    compensation::ModelView mv{view.width,       view.height,     view.triangle,  view.distance,
                               view.point_model, view.normal_cam, renderer.rays()};
    cv::Mat target, distance, keys;
    ASSERT_TRUE(compensation::render_target(mv, camera, texture, keying, target, distance, keys).is_ok());
    mv.cover = cv::Rect(view.roi_x0, view.roi_y0, view.roi_x1 - view.roi_x0, view.roi_y1 - view.roi_y0);
    ASSERT_FALSE(mv.cover.empty());
    ASSERT_TRUE(
        compensation::render_target(mv, camera, texture, keying, kept_target, kept_distance, kept_keys, {}, &written)
            .is_ok());
    EXPECT_EQ(written, mv.cover);
    EXPECT_EQ(cv::norm(target, kept_target, cv::NORM_INF), 0) << "x " << x;
    EXPECT_EQ(std::memcmp(distance.data, kept_distance.data, distance.total() * distance.elemSize()), 0) << "x " << x;
    EXPECT_EQ(cv::norm(keys, kept_keys, cv::NORM_INF), 0) << "x " << x;
    std::vector<compensation::ColumnSpan> rows(static_cast<std::size_t>(ph)), scanned_rows(rows.size());
    const cv::Rect whole = compensation::surface_roi(distance, projector_of_camera, pw, rows);
    const cv::Rect scanned =
        compensation::surface_roi(kept_distance, projector_of_camera, pw, scanned_rows, 2, mv.cover);
    EXPECT_EQ(whole, scanned);
    EXPECT_FALSE(whole.empty());
    for (std::size_t r = 0; r < rows.size(); ++r) {
      EXPECT_EQ(rows[r].x0, scanned_rows[r].x0) << "row " << r;
      EXPECT_EQ(rows[r].x1, scanned_rows[r].x1) << "row " << r;
    }
    ++poses;
  }
  EXPECT_EQ(poses, 7);
}

}  // namespace
}  // namespace fabmark::render
