// SPDX-License-Identifier: MIT
// Image textures on the target: the mip pyramid's filter, bilinear and trilinear
// sampling against colours computed from the UVs, the UV map at the vertices,
// the highlight for a placed viewer, and every refusal naming its file.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "app/compensation/mip_pyramid.hpp"
#include "app/compensation/target_appearance.hpp"
#include "app/compensation/texture_file.hpp"
#include "app/compensation/texture_library.hpp"
#include "app/compensation/triangle_uvs.hpp"
#include "app/image/image_io.hpp"
#include "image_texture_fixture.hpp"

namespace fabmark::compensation {
namespace {

using testing::QuadView;
using testing::temp_folder;
using testing::unit_quad;

// A target byte is round(255 c): within half a level of 255 c. The rest of each
// tolerance below is float rounding (well under 1e-3 of a level).
constexpr double kQuantisation = 0.5 + 1e-3;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

bool mentions(const Status& s, const std::string& what) {
  return std::string(s.message()).find(what) != std::string::npos;
}

TEST(TextureMipPyramid, LevelsHalveAndAverageTwoByTwo) {
  cv::Mat img(8, 4, CV_8UC3);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 4; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 0, static_cast<std::uint8_t>(8 * (4 * y + x)));
  auto p = MipPyramid::build(img, "t");
  ASSERT_TRUE(p.is_ok()) << p.status().c_str();
  ASSERT_EQ(p->levels(), 4);  // 4x8, 2x4, 1x2, 1x1
  EXPECT_EQ(p->width(1), 2);
  EXPECT_EQ(p->height(1), 4);
  EXPECT_EQ(p->width(3), 1);
  EXPECT_EQ(p->height(3), 1);
  // Level 1 texel (0, 0): red of (0,0), (1,0), (0,1), (1,1) = 0, 8, 32, 40 -> 20
  // (BGR in, RGB stored: the red channel is the image's third).
  EXPECT_NEAR(p->texel(1, 0, 0)[0] * 255, 20, 1e-3);
  EXPECT_NEAR(p->texel(1, 0, 0)[2] * 255, 0, 1e-3);
  // The top level is the mean of the image, 8 * 15.5 = 124, up to the rounding of
  // the levels (half a level each, three levels).
  EXPECT_NEAR(p->texel(3, 0, 0)[0] * 255, 124, 1.5);
}

TEST(TextureMipPyramid, TrilinearIsTheBlendOfTheTwoLevelsAround) {
  std::mt19937 rng(7);
  cv::Mat img(64, 64, CV_8UC3);
  cv::randu(img, 0, 256);
  auto p = MipPyramid::build(img, "t");
  ASSERT_TRUE(p.is_ok());
  const Eigen::Vector2f uv(0.3f, 0.71f);
  const Eigen::Vector3f blend = 0.75f * p->bilinear(2, uv) + 0.25f * p->bilinear(3, uv);
  EXPECT_LT((p->sample(uv, 2.25f) - blend).norm(), 1e-6f);
  EXPECT_LT((p->sample(uv, -3.f) - p->bilinear(0, uv)).norm(), 1e-6f);                // magnified
  EXPECT_LT((p->sample(uv, 40.f) - p->bilinear(p->levels() - 1, uv)).norm(), 1e-6f);  // beyond the top
}

// The UV of a point is the barycentric blend of the corner UVs: at corner 0 the
// map adds nothing to it (exact); at corners 1 and 2 the dual basis gives 1 and 0
// up to float rounding of two dot products of ~100 mm vectors (a few float
// epsilons relative to |uv| <= 1: 8 epsilon is the bound used).
TEST(TextureTriangleUvs, AVertexGetsItsOwnUv) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> pos(-100.f, 100.f), tex(0.f, 1.f);
  geometry::TriangleMesh m;
  for (int k = 0; k < 30; ++k) m.vertices.emplace_back(pos(rng), pos(rng), pos(rng));
  for (std::uint32_t t = 0; t < 10; ++t) {
    m.triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
    m.corner_uvs.push_back({Eigen::Vector2f(tex(rng), tex(rng)), Eigen::Vector2f(tex(rng), tex(rng)),
                            Eigen::Vector2f(tex(rng), tex(rng))});
  }
  const TriangleUvs uvs(m);
  ASSERT_TRUE(uvs.has_uvs());
  const float tol = 8 * std::numeric_limits<float>::epsilon();
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    EXPECT_EQ(uvs.uv(t, m.vertices[m.triangles[t][0]]), m.corner_uvs[t][0]);
    for (int k = 1; k < 3; ++k) {
      const Eigen::Vector2f got = uvs.uv(t, m.vertices[m.triangles[t][static_cast<std::size_t>(k)]]);
      EXPECT_NEAR(got.x(), m.corner_uvs[t][static_cast<std::size_t>(k)].x(), tol) << t << " corner " << k;
      EXPECT_NEAR(got.y(), m.corner_uvs[t][static_cast<std::size_t>(k)].y(), tol) << t << " corner " << k;
    }
    // The centroid gets the mean UV.
    const Eigen::Vector3f c =
        (m.vertices[m.triangles[t][0]] + m.vertices[m.triangles[t][1]] + m.vertices[m.triangles[t][2]]) / 3.f;
    const Eigen::Vector2f mean = (m.corner_uvs[t][0] + m.corner_uvs[t][1] + m.corner_uvs[t][2]) / 3.f;
    EXPECT_LT((uvs.uv(t, c) - mean).norm(), 1e-5f);
  }
  geometry::TriangleMesh bare = m;
  bare.corner_uvs.clear();
  EXPECT_FALSE(TriangleUvs(bare).has_uvs());
}

struct Loaded {
  std::string dir, path;
  TextureLibrary library;
  int slot = -1;
};

// Left half red, right half blue, 64 x 64.
void load_two_colour(Loaded& l) {
  l.dir = temp_folder();
  l.path = l.dir + "/two.png";
  cv::Mat img(64, 64, CV_8UC3, cv::Scalar(0, 0, 255));        // BGR: red
  img(cv::Rect(32, 0, 32, 64)).setTo(cv::Scalar(255, 0, 0));  // blue
  ASSERT_TRUE(image::write_image(l.path, img).is_ok());
  auto slot = l.library.load(l.path);
  ASSERT_TRUE(slot.is_ok()) << slot.status().c_str();
  l.slot = *slot;
}

// Magnified 2x (two pixels a texel, level 0): away from the colour boundary each
// pixel has the image's colour in [low, high]; beside it the bilinear weights
// follow from the UVs: pixel x samples texel coordinate u 64 - 0.5 = x / 2 - 0.25,
// so pixel 63 is 3/4 texel 31 (red) and 1/4 texel 32 (blue), pixel 64 the reverse.
TEST(ImageTexture, AQuadShowsTheImageThroughItsUvs) {
  Loaded l;
  load_two_colour(l);
  const geometry::TriangleMesh quad = unit_quad();
  const TriangleUvs uvs(quad);
  const QuadView q(128, 128, 0.5f / 128, 1.f / 128, 1 - 0.5f / 128, 1.f / 128);
  SurfaceTexture tex;
  tex.image = static_cast<std::int8_t>(l.slot);
  cv::Mat target, distance, keys;
  ASSERT_TRUE(
      render_target(q.view(), q.camera, tex, SurfaceKeying{}, target, distance, keys, {&l.library, &uvs, {}}).is_ok());
  const auto expect = [&](int x, int y, float red_share) {
    const cv::Vec3b px = target.at<cv::Vec3b>(y, x);  // the target is RGB
    const Eigen::Vector3f c = tex.in_range(Eigen::Vector3f(red_share, 0, 1 - red_share)) * 255.f;
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(px[ch], c[ch], kQuantisation) << x << "," << y << " ch " << ch;
  };
  for (const int y : {3, 40, 64, 100, 125}) {
    expect(5, y, 1.f);
    expect(30, y, 1.f);
    expect(63, y, 0.75f);
    expect(64, y, 0.25f);
    expect(97, y, 0.f);
    expect(124, y, 0.f);
  }
}

// A one-texel checker (256 x 256) seen 8 times minified: every camera pixel
// covers 8 x 8 texels, level of detail log2(8) = 3, whose texels are the mean,
// 127.5, as 128 (each level rounds its mean; 2 white + 2 black rounds up to 128
// and stays there). So every pixel is in_range(128 / 255) within the target's
// half a level. Point sampling of level 0 at the same UVs (pixel centres on texel
// centres, every eighth texel: all of one parity) gives one of the two colours
// everywhere: a solid aliased field, half the range away from the mean.
TEST(ImageTexture, AMinifiedCheckerShowsItsMeanWhereLevelZeroWouldAlias) {
  const std::string dir = temp_folder();
  const std::string path = dir + "/checker.png";
  cv::Mat img(256, 256, CV_8UC3);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b::all((x + y) % 2 == 0 ? 255 : 0);
  ASSERT_TRUE(image::write_image(path, img).is_ok());
  TextureLibrary library;
  auto slot = library.load(path);
  ASSERT_TRUE(slot.is_ok()) << slot.status().c_str();
  const geometry::TriangleMesh quad = unit_quad();
  const TriangleUvs uvs(quad);
  const QuadView q(32, 32, 0.5f / 256, 8.f / 256, 1 - 0.5f / 256, 8.f / 256);
  SurfaceTexture tex;
  tex.image = static_cast<std::int8_t>(*slot);
  cv::Mat target, distance, keys;
  ASSERT_TRUE(
      render_target(q.view(), q.camera, tex, SurfaceKeying{}, target, distance, keys, {&library, &uvs, {}}).is_ok());
  const double mean = tex.in_range(Eigen::Vector3f::Constant(128.f / 255.f))[0] * 255.0;
  const double true_mean = tex.in_range(Eigen::Vector3f::Constant(0.5f))[0] * 255.0;
  ASSERT_NEAR(mean, true_mean, 0.5 * (tex.high - tex.low) + 1e-3);  // the pyramid's rounding, scaled into range
  double sum = 0;
  double alias_gap = std::numeric_limits<double>::infinity();
  const MipPyramid& p = *library.at(*slot);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const cv::Vec3b px = target.at<cv::Vec3b>(y, x);
      for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(px[ch], mean, kQuantisation) << x << "," << y;
      sum += px[0];
      const std::size_t i = static_cast<std::size_t>(y) * 32 + static_cast<std::size_t>(x);
      const Eigen::Vector2f uv = uvs.uv(static_cast<std::size_t>(q.triangle[i]), q.point[i]);
      const double level0 = tex.in_range(p.sample(uv, 0.f))[0] * 255.0;
      alias_gap = std::min(alias_gap, std::abs(level0 - true_mean));
    }
  EXPECT_NEAR(sum / (32 * 32), true_mean, 0.5 * (tex.high - tex.low) + kQuantisation);
  // Level 0 is off by half the range at every pixel (less float rounding).
  EXPECT_GT(alias_gap, 0.5 * (tex.high - tex.low) * 255.0 - 0.01);
}

// The highlight of a light at the camera seen by an eye elsewhere: on a plane
// square to the camera at D = 500 mm, with the eye at (2a, 0, 0) the mirror point
// (where the Blinn-Phong half vector is the normal) is x = a on the plane, pixel
// cx + f a / D; without a viewer the peak is on the axis, as before. A sharp
// highlight (shininess 200) and the middle of the brightest bytes' run: near the
// peak cos^n falls by 1 - n theta^2 / 2, so the top byte level spans theta of
// sqrt(2 * 0.5 / (n * 0.4 * 255)), 0.005 rad, about 2 pixels of view here, and the
// perspective makes the run slightly lopsided with a viewer: 2 pixels of tolerance.
TEST(ImageTexture, TheHighlightIsWhereThePlacedViewerSeesIt) {
  QuadView q(301, 3, 0, 0, 0, 0);  // plane points are set below; uniform colour
  q.camera.fx = q.camera.fy = 250;
  q.camera.cx = 150;
  q.camera.cy = 1;
  for (int y = 0; y < q.height; ++y)
    for (int x = 0; x < q.width; ++x) {
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(q.width) + static_cast<std::size_t>(x);
      const Eigen::Vector3d ray = *q.camera.ray(Eigen::Vector2d(x, y));
      q.distance[i] = static_cast<float>(500.0 / ray.z());
      q.triangle[i] = 0;
    }
  SurfaceTexture tex;
  tex.pattern = Pattern::uniform;
  tex.specular = 0.4f;
  tex.shininess = 200;
  const auto peak_column = [&](const SurfaceTexture& t) {
    cv::Mat target, distance, keys;
    EXPECT_TRUE(render_target(q.view(), q.camera, t, SurfaceKeying{}, target, distance, keys).is_ok());
    int top = -1, first = -1, last = -1;
    for (int x = 0; x < q.width; ++x) {
      const int v = target.at<cv::Vec3b>(1, x)[0];
      if (v > top)
        top = v, first = last = x;
      else if (v == top)
        last = x;
    }
    return 0.5 * (first + last);
  };
  EXPECT_NEAR(peak_column(tex), 150, 0.5);
  const double a = 100;
  tex.place_viewer(Eigen::Vector3f(static_cast<float>(2 * a), 0, 0));
  EXPECT_NEAR(peak_column(tex), 150 + 250 * a / 500, 2);
  // An eye behind the plane sees no highlight at all.
  tex.place_viewer(Eigen::Vector3f(0, 0, 1000));
  cv::Mat target, distance, keys;
  ASSERT_TRUE(render_target(q.view(), q.camera, tex, SurfaceKeying{}, target, distance, keys).is_ok());
  const auto matte = static_cast<int>(std::lround(tex.colour(Eigen::Vector3f::Zero())[0] * 255));
  for (int x = 0; x < q.width; ++x) EXPECT_EQ(target.at<cv::Vec3b>(1, x)[0], matte) << x;
  // The rasteriser's rays handed in the view (the stage's way: no undistortion per
  // pixel per frame) give the same highlight: the same rays, in float, so at most
  // one byte level apart.
  std::vector<Eigen::Vector3f> rays(q.triangle.size());
  for (int y = 0; y < q.height; ++y)
    for (int x = 0; x < q.width; ++x)
      rays[static_cast<std::size_t>(y) * static_cast<std::size_t>(q.width) + static_cast<std::size_t>(x)] =
          q.camera.ray(Eigen::Vector2d(x, y))->normalized().cast<float>();
  ModelView given = q.view();
  given.rays = rays;
  tex.place_viewer(Eigen::Vector3f(static_cast<float>(2 * a), 0, 0));
  cv::Mat undistorted, from_rays;
  ASSERT_TRUE(render_target(q.view(), q.camera, tex, SurfaceKeying{}, undistorted, distance, keys).is_ok());
  ASSERT_TRUE(render_target(given, q.camera, tex, SurfaceKeying{}, from_rays, distance, keys).is_ok());
  for (std::size_t i = 0; i < undistorted.total() * 3; ++i)
    ASSERT_LE(std::abs(undistorted.data[i] - from_rays.data[i]), 1) << "byte " << i;
}

TEST(ImageTexture, TheTargetRefusesAnImageWithoutUvsNamingTheImage) {
  Loaded l;
  load_two_colour(l);
  geometry::TriangleMesh bare = unit_quad();
  bare.corner_uvs.clear();
  const TriangleUvs none(bare);
  const QuadView q(16, 16, 0.5f / 16, 1.f / 16, 1 - 0.5f / 16, 1.f / 16);
  SurfaceTexture tex;
  tex.image = static_cast<std::int8_t>(l.slot);
  cv::Mat target, distance, keys;
  const Status s =
      render_target(q.view(), q.camera, tex, SurfaceKeying{}, target, distance, keys, {&l.library, &none, {}});
  EXPECT_FALSE(s.is_ok());
  EXPECT_TRUE(mentions(s, l.path)) << s.c_str();
  tex.image = 5;  // never loaded
  EXPECT_FALSE(
      render_target(q.view(), q.camera, tex, SurfaceKeying{}, target, distance, keys, {&l.library, &none, {}}).is_ok());
}

TEST(TextureFile, AnMtlOrObjNamesItsDiffuseMapRelativeToItself) {
  const std::string dir = temp_folder();
  ASSERT_EQ(::mkdir((dir + "/maps").c_str(), 0755), 0);
  write_text(dir + "/maps/m.mtl", "# exported\nnewmtl plain\nKd 1 1 1\nnewmtl wood\nmap_Kd -s 1 1 1 wood.png\n");
  auto from_mtl = texture_image_path(dir + "/maps/m.mtl");
  ASSERT_TRUE(from_mtl.is_ok()) << from_mtl.status().c_str();
  EXPECT_EQ(*from_mtl, dir + "/maps/wood.png");
  write_text(dir + "/thing.obj", "mtllib maps/m.mtl\nv 0 0 0\nusemtl wood\nf 1 1 1\n");
  auto from_obj = texture_image_path(dir + "/thing.obj");
  ASSERT_TRUE(from_obj.is_ok()) << from_obj.status().c_str();
  EXPECT_EQ(*from_obj, dir + "/maps/wood.png");
  EXPECT_TRUE(names_texture_file("a/b.JPG"));
  EXPECT_TRUE(names_texture_file("b.obj"));
  EXPECT_FALSE(names_texture_file("giraffe"));
  EXPECT_FALSE(names_texture_file("dir.png/giraffe"));
}

// Every refusal names the file a person has to fix, and says what is wrong.
TEST(TextureLibrary, EachRefusalNamesTheFile) {
  const std::string dir = temp_folder();
  TextureLibrary library;
  const auto refused = [&](const std::string& path, const std::string& named, const std::string& why) {
    auto r = library.load(path);
    ASSERT_FALSE(r.is_ok()) << path;
    EXPECT_TRUE(mentions(r.status(), named)) << r.status().c_str();
    EXPECT_TRUE(mentions(r.status(), why)) << r.status().c_str();
  };
  refused(dir + "/missing.png", dir + "/missing.png", "");  // unreadable
  write_text(dir + "/garbage.png", "this is no picture");
  refused(dir + "/garbage.png", dir + "/garbage.png", "not a PNG");  // undecodable
  ASSERT_TRUE(
      image::write_image(dir + "/wide.png", cv::Mat(2, MipPyramid::kMaxSide + 1, CV_8UC3, cv::Scalar::all(9))).is_ok());
  refused(dir + "/wide.png", dir + "/wide.png", "4096");  // too large
  write_text(dir + "/plain.mtl", "newmtl plain\nKd 0.5 0.5 0.5\n");
  refused(dir + "/plain.mtl", dir + "/plain.mtl", "map_Kd");  // MTL without a map
  write_text(dir + "/plain.obj", "mtllib plain.mtl\nusemtl plain\nv 0 0 0\n");
  refused(dir + "/plain.obj", dir + "/plain.obj", "map_Kd");
  write_text(dir + "/lost.mtl", "newmtl x\nmap_Kd gone.png\n");
  refused(dir + "/lost.mtl", dir + "/gone.png", "lost.mtl");  // the map names a missing image
  refused(dir + "/model.stl", dir + "/model.stl", ".png");    // not a texture file
  EXPECT_EQ(library.size(), 0);
  // Eight pictures fill it; loading one again gives its slot; a ninth is refused.
  for (int k = 0; k < TextureLibrary::kSlots; ++k) {
    const std::string path = dir + "/p" + std::to_string(k) + ".png";
    ASSERT_TRUE(image::write_image(path, cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(20 * k))).is_ok());
    auto slot = library.load(path);
    ASSERT_TRUE(slot.is_ok()) << slot.status().c_str();
    EXPECT_EQ(*slot, k);
  }
  EXPECT_EQ(*library.load(dir + "/p3.png"), 3);
  ASSERT_TRUE(image::write_image(dir + "/ninth.png", cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(1))).is_ok());
  refused(dir + "/ninth.png", dir + "/ninth.png", "full");
  EXPECT_EQ(library.size(), TextureLibrary::kSlots);
  EXPECT_NEAR(library.at(2)->texel(0, 0, 0)[0] * 255, 40, 1e-3);
  EXPECT_EQ(library.at(TextureLibrary::kSlots), nullptr);
  EXPECT_EQ(library.at(-1), nullptr);
}

}  // namespace
}  // namespace fabmark::compensation
