// SPDX-License-Identifier: MIT
#include "app/geometry/rigid_transform.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <random>
#include <vector>

namespace fabmark::geometry {
namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

std::vector<Vec2> read_points(const cv::FileNode& node) {
  std::vector<Vec2> out;
  for (const auto& p : node) out.emplace_back(static_cast<double>(p[0]), static_cast<double>(p[1]));
  return out;
}

TEST(Umeyama, ReproducesThePapersWorkedExample) {
  cv::FileStorage fs(std::string(FABMARK_TEST_DATA) + "/umeyama_example.json", cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  const auto x = read_points(fs["x"]);
  const auto y = read_points(fs["y"]);
  ASSERT_EQ(x.size(), 3u);
  const auto fit = fit_similarity<2>(x, y, true);
  ASSERT_TRUE(fit.is_ok()) << fit.status().message();
  const cv::FileNode r = fs["result"];
  EXPECT_NEAR(fit->scale, static_cast<double>(r["c"]), 1e-4);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(fit->R(i, j), static_cast<double>(r["R"][i][j]), 1e-4);
    EXPECT_NEAR(fit->t(i), static_cast<double>(r["t"][i]), 1e-4);
  }
  EXPECT_NEAR(fit->mean_squared_error, static_cast<double>(r["e2"]), 1e-4);
  // The example exists to show the reflection guard: the plain SVD answer has det -1.
  EXPECT_NEAR(fit->R.determinant(), 1.0, 1e-12);
}

TEST(Umeyama, RigidVariantMatchesEigensAnswerOnTheExample) {
  cv::FileStorage fs(std::string(FABMARK_TEST_DATA) + "/umeyama_example.json", cv::FileStorage::READ);
  const auto fit = fit_similarity<2>(read_points(fs["x"]), read_points(fs["y"]), false);
  ASSERT_TRUE(fit.is_ok());
  const cv::FileNode r = fs["rigid_no_scale_variant_eigen"];
  EXPECT_NEAR(fit->t(0), static_cast<double>(r["t"][0]), 1e-4);
  EXPECT_NEAR(fit->t(1), static_cast<double>(r["t"][1]), 1e-4);
  EXPECT_DOUBLE_EQ(fit->scale, 1.0);
}

TEST(Umeyama, RecoversRandomRigidTransformsWithinTheNoiseBound) {
  std::mt19937 rng(1234);
  std::normal_distribution<double> noise(0.0, 0.1);  // 0.1 mm per coordinate
  std::uniform_real_distribution<double> u(-60, 60);
  for (int trial = 0; trial < 50; ++trial) {
    const RigidTransform truth{rotation_from_axis_angle(Vec3(u(rng), u(rng), u(rng)).normalized() * (u(rng) / 20)),
                               Vec3(u(rng), u(rng), 500 + u(rng))};
    std::vector<Vec3> model, measured;
    for (int i = 0; i < 20; ++i) {
      model.emplace_back(u(rng), u(rng), u(rng));
      measured.push_back(truth.apply(model.back()) + Vec3(noise(rng), noise(rng), noise(rng)));
    }
    const auto fit = fit_rigid(model, measured);
    ASSERT_TRUE(fit.is_ok());
    // For n points spread over ~120 mm, the centroid error is sigma / sqrt(n) and the
    // rotation error about sigma / (spread * sqrt(n)): ~0.02 mm and ~0.0004 rad.
    // Bounds at 5 sigma.
    // The model origin is near the centroid, so t is as well determined.
    EXPECT_LT((fit->t - truth.t).norm(), 0.5);
    EXPECT_LT(fit->rotation_angle_to(truth), 5 * 0.1 / (35 * std::sqrt(20.0)));
    Vec3 centroid = Vec3::Zero();
    for (const auto& p : model) centroid += p;
    centroid /= 20;
    EXPECT_LT((fit->apply(centroid) - truth.apply(centroid)).norm(), 5 * 0.1 * std::sqrt(3.0 / 20));
  }
}

TEST(Umeyama, MirroredDataNeverGivesAReflection) {
  // A point set and its mirror image: the best proper rotation, never det = -1.
  std::vector<Vec3> a{{0, 0, 0}, {10, 0, 0}, {0, 20, 0}, {0, 0, 30}, {5, 5, 5}};
  std::vector<Vec3> b;
  for (const auto& p : a) b.emplace_back(-p.x(), p.y(), p.z());
  const auto fit = fit_similarity<3>(a, b, false);
  ASSERT_TRUE(fit.is_ok());
  EXPECT_NEAR(fit->R.determinant(), 1.0, 1e-12);
}

TEST(Umeyama, RejectsDegenerateInput) {
  std::vector<Vec3> one{{1, 2, 3}}, line{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  EXPECT_FALSE(fit_rigid(one, one).is_ok());
  EXPECT_FALSE(fit_rigid(line, line).is_ok());
  std::vector<Vec3> nan{{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}};
  EXPECT_EQ(fit_rigid(nan, nan).status().code(), ErrorCode::invalid_argument);
  std::vector<Vec3> three{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_FALSE(fit_rigid(three, line).is_ok());
}

TEST(Umeyama, PlanarPointsStillGiveTheUniqueRotation) {
  const RigidTransform truth{rotation_from_axis_angle(Vec3(0.3, -0.5, 0.8)), Vec3(5, -3, 400)};
  std::vector<Vec3> model{{0, 0, 0}, {40, 0, 0}, {0, 30, 0}, {25, 25, 0}}, measured;
  for (const auto& p : model) measured.push_back(truth.apply(p));
  const auto fit = fit_rigid(model, measured);
  ASSERT_TRUE(fit.is_ok());
  EXPECT_LT(fit->rotation_angle_to(truth), 1e-9);
  EXPECT_LT((fit->t - truth.t).norm(), 1e-9);
}

}  // namespace
}  // namespace fabmark::geometry
