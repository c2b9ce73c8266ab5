// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "app/rig/rig_file.hpp"
#include "platform/atomic_file.hpp"

namespace fabmark::rig {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("fabmark_rig_" + std::to_string(::getpid()) + name)).string();
}

TEST(VirtualWorld, DefaultRigRoundTrips) {
  const VirtualWorld rig = VirtualWorld::paper_default();
  const std::string path = temp_path(".yaml");
  ASSERT_TRUE(write_rig_file(path, perfect_rig_file(rig)).is_ok());
  const auto file = read_rig_file(path);
  ASSERT_TRUE(file.is_ok()) << file.status().message();
  const Result<VirtualWorld> back = virtual_world(*file);
  ASSERT_TRUE(back.is_ok()) << back.status().message();
  EXPECT_DOUBLE_EQ(back->ir.left.fx, rig.ir.left.fx);
  EXPECT_DOUBLE_EQ(back->ir.right.distortion.k1, rig.ir.right.distortion.k1);
  EXPECT_LT((back->ir.right_from_left.R - rig.ir.right_from_left.R).norm(), 1e-12);
  EXPECT_LT((back->rgb_from_left.t - rig.rgb_from_left.t).norm(), 1e-9);
  EXPECT_EQ(back->ir_sources.size(), 2u);
  EXPECT_EQ(back->projector.width, 1280);
  EXPECT_EQ(back->projector.height, 800);
  std::filesystem::remove(path);
}

TEST(VirtualWorld, DefaultRigMatchesThePapersGeometry) {
  const VirtualWorld rig = VirtualWorld::paper_default();
  // The working centre is 500 mm from both IR cameras.
  EXPECT_NEAR(rig.working_centre_left.norm(), 500, 1e-9);
  EXPECT_NEAR(rig.ir.right_from_left.apply(rig.working_centre_left).norm(), 500, 1e-9);
  // ... and on both optical axes.
  const Eigen::Vector3d in_right = rig.ir.right_from_left.apply(rig.working_centre_left);
  EXPECT_NEAR(in_right.x(), 0, 1e-9);
  EXPECT_NEAR(in_right.y(), 0, 1e-9);
  // RGB camera ~1000 mm from it, looking at it.
  const Eigen::Vector3d in_rgb = rig.rgb_from_left.apply(rig.working_centre_left);
  EXPECT_NEAR(in_rgb.norm(), 1000, 1e-6);
  EXPECT_NEAR(in_rgb.x(), 0, 1e-6);
  EXPECT_NEAR(in_rgb.y(), 0, 1e-6);
}

TEST(VirtualWorld, BadFilesAreRejectedNamingTheKey) {
  const std::string path = temp_path("_bad.yaml");
  struct Case {
    std::string text;
    const char* expect;
  };
  const std::string head = "%YAML:1.0\n---\nfabmark_rig_version: 2\n";
  const std::string cam =
      "  camera_matrix: !!opencv-matrix\n    rows: 3\n    cols: 3\n    dt: d\n    data: [1800, 0, 640, 0, 1800, 480, "
      "0, 0, 1]\n"
      "  image_size: [1280, 960]\n";
  const Case cases[] = {
      {"", "empty"},
      {head + "ir_right:\n" + cam, "ir_right/distortion_coefficients: missing"},
      {head + "ir_left:\n  image_size: [1280, 960]\nir_right:\n" + cam, "ir_left/camera_matrix"},
      {head + "ir_left:\n" + cam + "  distortion_coefficients: [0, 0, 0, 0, 0]\n", "ir_left/R: missing"},
      {head + "ir_left:\n  camera_matrix: [1, 2, 3]\n  image_size: [1280, 960]\n", "ir_left/camera_matrix"},
  };
  for (const auto& c : cases) {
    ASSERT_TRUE(write_file_atomic(path, c.text).is_ok());
    const auto r = read_rig_file(path);
    ASSERT_FALSE(r.is_ok()) << c.expect;
    EXPECT_NE(r.status().message().find(c.expect), std::string_view::npos) << r.status().message();
  }
  std::filesystem::remove(path);
  EXPECT_EQ(read_rig_file("/no/such/rig.yaml").status().code(), ErrorCode::not_found);
}

// Every effect's key survives the file, and a bad value is named by its key's path.
TEST(VirtualWorld, EffectKeysRoundTripAndBadValuesNameTheirKey) {
  VirtualWorld rig = VirtualWorld::paper_default();
  rig.radiometry.projector_aperture_mm = 7.5;
  rig.radiometry.projector_focus_mm = 950;
  rig.radiometry.ambient_sky_fraction = 0.3;
  rig.vignetting = {0.5, 1.5, 2};
  rig.gloss = {0.04, 35};
  rig.print.dot_gain = 0.15;
  rig.print.ink_density_rgb = Eigen::Vector3d(0.9, 1.0, 1.1);
  rig.print.edge_blur_s = 0.02;
  rig.ir_exposure_ms = 3;
  const std::string path = temp_path("_effects.yaml");
  ASSERT_TRUE(write_rig_file(path, perfect_rig_file(rig)).is_ok());
  const auto file = read_rig_file(path);
  ASSERT_TRUE(file.is_ok()) << file.status().message();
  const Result<VirtualWorld> back = virtual_world(*file);
  ASSERT_TRUE(back.is_ok()) << back.status().message();
  EXPECT_DOUBLE_EQ(back->radiometry.projector_gamma, rig.radiometry.projector_gamma);
  EXPECT_DOUBLE_EQ(back->radiometry.projector_black, rig.radiometry.projector_black);
  EXPECT_DOUBLE_EQ(back->radiometry.projector_aperture_mm, 7.5);
  EXPECT_DOUBLE_EQ(back->radiometry.projector_focus_mm, 950);
  EXPECT_DOUBLE_EQ(back->radiometry.ambient_sky_fraction, 0.3);
  EXPECT_DOUBLE_EQ(back->vignetting.projector, 0.5);
  EXPECT_DOUBLE_EQ(back->vignetting.rgb, 1.5);
  EXPECT_DOUBLE_EQ(back->vignetting.ir, 2);
  EXPECT_DOUBLE_EQ(back->gloss.fresnel_f0, 0.04);
  EXPECT_DOUBLE_EQ(back->gloss.exponent, 35);
  EXPECT_DOUBLE_EQ(back->print.dot_gain, 0.15);
  EXPECT_LT((back->print.ink_density_rgb - rig.print.ink_density_rgb).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(back->print.edge_blur_s, 0.02);
  EXPECT_DOUBLE_EQ(back->ir_exposure_ms, 3);

  struct Bad {
    void (*mutate)(VirtualWorld&);
    const char* expect;
  };
  const Bad bad[] = {
      {[](VirtualWorld& w) { w.print.dot_gain = 0.9; }, "virtual/print/dot_gain"},
      {[](VirtualWorld& w) { w.print.ink_density_rgb.x() = -1; }, "virtual/print/ink_density_rgb"},
      {[](VirtualWorld& w) { w.gloss.fresnel_f0 = 2; }, "virtual/gloss/fresnel_f0"},
      {[](VirtualWorld& w) { w.vignetting.ir = -1; }, "virtual/vignetting/ir"},
      {[](VirtualWorld& w) { w.ir_exposure_ms = 500; }, "virtual/ir_exposure_ms"},
      {[](VirtualWorld& w) { w.radiometry.ambient_sky_fraction = 2; }, "virtual/radiometry/ambient_sky_fraction"},
      {[](VirtualWorld& w) { w.radiometry.projector_aperture_mm = -3; }, "virtual/radiometry/projector_aperture_mm"},
  };
  for (const Bad& b : bad) {
    VirtualWorld w = VirtualWorld::paper_default();
    b.mutate(w);
    ASSERT_TRUE(write_rig_file(path, perfect_rig_file(w)).is_ok());
    const auto r = read_rig_file(path);
    ASSERT_FALSE(r.is_ok()) << b.expect;
    EXPECT_NE(r.status().message().find(b.expect), std::string_view::npos) << r.status().message();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace fabmark::rig
