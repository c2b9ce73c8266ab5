// SPDX-License-Identifier: MIT
// Stereo matching, pose refinement and the per-frame registration (full and
// tracking) on rendered stereo charts of the cone layout.
#include "app/registration/registration.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "app/geometry/primitives.hpp"
#include "app/markers/spread.hpp"
#include "tests/unit/registration/scene.hpp"

namespace fabmark::registration {
namespace {

const markers::MarkerLayout& cone_layout() {
  static const markers::MarkerLayout layout = *markers::spread_markers(geometry::make_cone(), "cone", {});
  return layout;
}

// The cone standing up in the image (model +z to camera -y), its centre 500 mm ahead.
geometry::RigidTransform cone_pose(double yaw = 0.3, double tilt = 0.2) {
  const Eigen::Matrix3d R = geometry::rotation_from_axis_angle(Eigen::Vector3d(tilt, 0, 0)) *
                            geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi / 2, 0, 0)) *
                            geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, yaw));
  return {R, Eigen::Vector3d(0, 0, 500) - R * Eigen::Vector3d(0, 0, 50)};
}

TEST(StereoMatching, TriangulatesEveryVisibleMarker) {
  const auto pair = test::paper_like_pair();
  const auto pose = cone_pose();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  const auto img = test::render(pair, pose, cone_layout(), tex);
  markers::MarkerDetector dl({}, 1280, 960), dr({}, 1280, 960);
  StereoConfig sc;
  sc.marker_size_min_mm = sc.marker_size_max_mm = cone_layout().markers[0].size;
  StereoMatcher matcher(pair, sc);
  const auto a = dl.detect(img.left);
  const auto b = dr.detect(img.right);
  const auto pts = matcher.match(a, b);
  int accurate = 0, spurious = 0;
  double worst = 0;
  for (const auto& p : pts) {
    double best = 1e9;
    for (const auto& m : cone_layout().markers) best = std::min(best, (pose.apply(m.centre) - p.point_left).norm());
    if (best < 1.0) {
      ++accurate;
      worst = std::max(worst, best);
    } else {
      ++spurious;
    }
  }
  std::printf("stereo: %zu left, %zu right, %zu points (%d spurious), worst 3-D error %.3f mm\n", a.size(), b.size(),
              pts.size(), spurious, worst);
  // Two markers on one epipolar line, one of them seen by one camera only, can
  // pair into a spurious point: identification ignores it; there must be few.
  EXPECT_GE(accurate, 5);
  EXPECT_LE(spurious, 1);
  EXPECT_LT(worst, 0.6);  // mm: 0.2 px at z = 500 mm, b = 150 mm, f = 1400 px is 0.34 mm in depth
}

TEST(PoseRefinement, RecoversAPerturbedPoseFromExactPixels) {
  const auto pair = test::paper_like_pair();
  const auto pose = cone_pose();
  std::vector<MarkerObservation> obs;
  for (const auto& m : cone_layout().markers) {
    const Eigen::Vector3d X = pose.apply(m.centre);
    if ((pose.R * m.normal).dot(X) >= 0) continue;
    obs.push_back({m.centre, *pair.left.project(X), *pair.right.project(pair.right_from_left.apply(X)), true, true});
  }
  const geometry::RigidTransform start{geometry::rotation_from_axis_angle(Eigen::Vector3d(0.02, -0.01, 0.03)) * pose.R,
                                       pose.t + Eigen::Vector3d(3, -2, 5)};
  const RefinedPose r = refine_pose(pair, obs, start);
  EXPECT_LT(r.rms_px, 1e-6);
  EXPECT_LT(test::marker_position_error_mm(cone_layout(), pose, r.pose), 1e-5);
}

struct Case {
  markers::Appearance appearance;
  double max_reprojection_px, max_position_mm;
};

class EndToEnd : public ::testing::TestWithParam<Case> {};

TEST_P(EndToEnd, FullThenTrackingWithinTargets) {
  const Case c = GetParam();
  const auto pair = test::paper_like_pair();
  markers::ChartLighting light;
  double sigma = 0;
  if (c.appearance == markers::Appearance::smoothing) sigma = 0.03;
  if (c.appearance == markers::Appearance::covering) light.contrast = 0.55, light.blur_sigma_px = 1.3;
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, sigma);
  Registration reg(pair, cone_layout(), {});
  for (int frame = 0; frame < 3; ++frame) {
    const auto pose = cone_pose(0.3 + 0.02 * frame, 0.2 - 0.01 * frame);
    light.seed = 10 + static_cast<std::uint64_t>(frame);
    const auto img = test::render(pair, pose, cone_layout(), tex, light);
    const PoseEstimate& e = reg.process(img.left, img.right);
    ASSERT_EQ(e.status, PoseStatus::ok) << "frame " << frame;
    EXPECT_EQ(e.tracked, frame > 0);
    const double pos = test::marker_position_error_mm(cone_layout(), pose, e.pose);
    std::printf("%s frame %d: %s, %zu markers, reprojection %.3f px, position %.3f mm, %.2f ms\n",
                markers::to_string(c.appearance), frame, e.tracked ? "tracked" : "full", reg.markers_used().size(),
                e.reprojection_px, pos, e.timings.total);
    EXPECT_LT(e.reprojection_px, c.max_reprojection_px);
    EXPECT_LT(pos, c.max_position_mm);
  }
}

INSTANTIATE_TEST_SUITE_P(Appearances, EndToEnd,
                         ::testing::Values(Case{markers::Appearance::naive, 0.5, 0.5},
                                           Case{markers::Appearance::smoothing, 0.5, 0.5},
                                           Case{markers::Appearance::covering, 0.8, 0.8}));

TEST(Tracking, KeepsThePoseWithThreeMarkers) {
  const auto pair = test::paper_like_pair();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  Registration reg(pair, cone_layout(), {});
  const auto pose = cone_pose();
  auto img = test::render(pair, pose, cone_layout(), tex);
  ASSERT_EQ(reg.process(img.left, img.right).status, PoseStatus::ok);
  // Keep only three of the visible markers in the next frame.
  markers::MarkerLayout three = cone_layout();
  three.markers.clear();
  for (int i : reg.markers_used()) {
    if (three.markers.size() < 3) three.markers.push_back(cone_layout().markers[static_cast<std::size_t>(i)]);
  }
  const auto moved = cone_pose(0.31, 0.2);
  img = test::render(pair, moved, three, tex);
  const PoseEstimate& e = reg.process(img.left, img.right);
  ASSERT_EQ(e.status, PoseStatus::ok);
  EXPECT_TRUE(e.tracked);
  EXPECT_EQ(reg.markers_used().size(), 3u);
  EXPECT_LT(test::marker_position_error_mm(cone_layout(), moved, e.pose), 1.0);
}

// A brisk hand: the cone crosses the view at 8 mm and 0.03 rad a pair (0.48 m/s at
// 60 Hz), 22 px a pair in these 1400 px cameras at 500 mm, beyond the 12 px gate
// round a marker predicted from the last pose alone. From the third pair on, the
// last two poses' velocity predicts it (motion_prior.hpp) and it is tracked.
TEST(Tracking, FollowsAFastObjectFromItsLastTwoPoses) {
  const auto pair = test::paper_like_pair();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  Registration reg(pair, cone_layout(), {});
  for (int frame = 0; frame < 8; ++frame) {
    geometry::RigidTransform pose = cone_pose(0.2 + 0.03 * frame);
    pose.t.x() += -28 + 8.0 * frame;
    const auto img = test::render(pair, pose, cone_layout(), tex);
    const PoseEstimate& e = reg.process(img.left, img.right);
    ASSERT_EQ(e.status, PoseStatus::ok) << "frame " << frame;
    // Frame 1 has no velocity yet: 22 px is outside the gate, so full identification.
    EXPECT_EQ(e.tracked, frame >= 2) << "frame " << frame;
    // Within the end-to-end target of the still cone (EndToEnd above, naive).
    EXPECT_LT(test::marker_position_error_mm(cone_layout(), pose, e.pose), 0.5) << "frame " << frame;
  }
}

// A flat plate of seven 12 mm markers facing the cameras; three of them lie 0.8 mm
// off one line 90 mm long. Once only those three are seen, a pose still fits them
// to a fraction of a pixel, but the rotation about their line rests on 0.8 mm of
// lever: it is reported as uncertain (from the prediction or from identification:
// the facing check identifies these three uniquely), never as ok, and tracking
// does not go on from it.
TEST(Tracking, ThreeMarkersNearlyInALineAreNotTrusted) {
  const auto pair = test::paper_like_pair();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  markers::MarkerLayout plate;
  plate.mesh = "plate";
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{
           {-45, 0}, {0, 0.8}, {45, 0}, {10, 40}, {-20, -35}, {30, -30}, {-30, 25}}) {
    markers::MarkerPlacement m;
    m.centre = Eigen::Vector3d(x, y, 0);
    m.size = 12;
    plate.markers.push_back(m);
  }
  plate.compute_distances();
  // Model +z (the plate's normal) towards the cameras, slightly tilted, 500 mm ahead.
  const auto plate_pose = [](double tilt) {
    const Eigen::Matrix3d R = geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi + tilt, 0.1, 0));
    return geometry::RigidTransform{R, Eigen::Vector3d(20, 0, 500)};
  };
  Registration reg(pair, plate, {});
  auto img = test::render(pair, plate_pose(0.2), plate, tex);
  const PoseEstimate& first = reg.process(img.left, img.right);
  ASSERT_EQ(first.status, PoseStatus::ok);
  EXPECT_EQ(reg.markers_used().size(), 7u);
  EXPECT_LT(first.uncertainty.displacement_mm, 1.0);
  markers::MarkerLayout line = plate;
  line.markers.resize(3);
  line.compute_distances();
  img = test::render(pair, plate_pose(0.21), line, tex);
  const PoseEstimate& e = reg.process(img.left, img.right);
  ASSERT_EQ(e.status, PoseStatus::uncertain);
  EXPECT_EQ(reg.markers_used().size(), 3u);
  EXPECT_GT(e.uncertainty.displacement_mm, 1.0);
  std::printf("three nearly in a line: %.2f deg, %.2f mm at the edge (1 sigma), reprojection %.3f px\n",
              e.uncertainty.rotation_deg, e.uncertainty.displacement_mm, e.reprojection_px);
  // Nothing to track from: the next frame of all seven markers is identified afresh.
  img = test::render(pair, plate_pose(0.22), plate, tex);
  const PoseEstimate& again = reg.process(img.left, img.right);
  ASSERT_EQ(again.status, PoseStatus::ok);
  EXPECT_FALSE(again.tracked);
}

// A plate carries the same triangle of markers twice, 300 mm apart, with two more
// markers beside the second copy. Only the first copy is in the images (the second
// lies beyond the image's edge). Distances cannot tell which copy is seen; but were
// it the second, its two neighbours would face the cameras squarely inside the
// images, and no detection is there. The first copy is chosen; without that
// argument the answer is ambiguous.
TEST(Registration, AnAssignmentThatPredictsMarkersNotThereIsRefused) {
  const auto pair = test::paper_like_pair();
  const markers::MarkerTexture tex(markers::kNaiveMarkerReflectance, 0);
  markers::MarkerLayout plate;
  plate.mesh = "plate";
  const std::vector<Eigen::Vector2d> triangle{{-30, 0}, {30, 0}, {5, 40}};
  std::vector<Eigen::Vector2d> at = triangle;
  for (const auto& p : triangle) at.push_back(p + Eigen::Vector2d(300, 0));
  at.emplace_back(300, -45);
  at.emplace_back(345, 35);
  for (const auto& p : at) {
    markers::MarkerPlacement m;
    m.centre = Eigen::Vector3d(p.x(), p.y(), 0);
    m.size = 12;
    plate.markers.push_back(m);
  }
  plate.compute_distances();
  // Model +z towards the cameras, the first triangle ahead of IR-left at 500 mm.
  const geometry::RigidTransform pose{
      geometry::rotation_from_axis_angle(Eigen::Vector3d(std::numbers::pi - 0.15, 0.1, 0)),
      Eigen::Vector3d(-10, 0, 500)};
  const auto img = test::render(pair, pose, plate, tex);
  // Three markers at one end of a 400 mm plate do not fix its far end to 1 mm (the
  // trust check, tested above, would call the pose uncertain): only identification
  // is under test here.
  RegistrationConfig config;
  config.max_displacement_sigma_mm = 1e9;
  config.absent_margin = 2;  // the choice is off by default (see RegistrationConfig)
  Registration reg(pair, plate, config);
  const PoseEstimate& e = reg.estimate(img.left, img.right);
  ASSERT_EQ(e.status, PoseStatus::ok);
  EXPECT_LT((e.pose.apply(Eigen::Vector3d(0, 13, 0)) - pose.apply(Eigen::Vector3d(0, 13, 0))).norm(), 1.0);  // mm
  RegistrationConfig blind = config;
  blind.absent_margin = 1000;  // never enough: distances and facing alone
  Registration without(pair, plate, blind);
  EXPECT_EQ(without.estimate(img.left, img.right).status, PoseStatus::ambiguous);
}

}  // namespace
}  // namespace fabmark::registration
