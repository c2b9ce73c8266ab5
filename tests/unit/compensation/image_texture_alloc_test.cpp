// SPDX-License-Identifier: MIT
// The target with an image texture allocates nothing per frame: the pyramid was
// built at load, the UV maps at the stage's creation, and the outputs are reused.
// This binary links the process-wide allocation counter (operator new and malloc).
#include <gtest/gtest.h>

#include "app/compensation/target_appearance.hpp"
#include "app/compensation/texture_library.hpp"
#include "app/compensation/triangle_uvs.hpp"
#include "app/image/image_io.hpp"
#include "image_texture_fixture.hpp"
#include "platform/allocation_counter.hpp"

namespace fabmark::compensation {
namespace {

TEST(ImageTextureAllocation, RenderTargetWithAnImageAllocatesNothing) {
  const std::string path = testing::temp_folder() + "/noise.png";
  cv::Mat img(300, 200, CV_8UC3);
  cv::randu(img, 0, 256);
  ASSERT_TRUE(image::write_image(path, img).is_ok());
  TextureLibrary library;
  auto slot = library.load(path);
  ASSERT_TRUE(slot.is_ok()) << slot.status().c_str();
  const geometry::TriangleMesh quad = testing::unit_quad();
  const TriangleUvs uvs(quad);
  // Minified about 3x, so trilinear sampling between levels runs, with a highlight
  // for a placed viewer.
  const testing::QuadView q(64, 64, 0.5f / 64, 1.f / 64, 1 - 0.5f / 64, 1.f / 64);
  SurfaceTexture tex;
  tex.image = static_cast<std::int8_t>(*slot);
  tex.specular = 0.3f;
  tex.place_viewer(Eigen::Vector3f(100, 0, -50));
  const TargetSources sources{&library, &uvs, {}};
  cv::Mat target, distance, keys;
  ASSERT_TRUE(render_target(q.view(), q.camera, tex, SurfaceKeying{}, target, distance, keys, sources).is_ok());
  const ModelView view = q.view();
  AllocationCounter::start();
  Status s;
  for (int frame = 0; frame < 5; ++frame)
    s = render_target(view, q.camera, tex, SurfaceKeying{}, target, distance, keys, sources);
  const std::uint64_t allocations = AllocationCounter::stop();
  ASSERT_TRUE(s.is_ok()) << s.c_str();
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace fabmark::compensation
