// SPDX-License-Identifier: MIT
// Scene files as a person writes them: read with the defaults the schema names,
// every key checked, and app/sim/README.md's table equal to the schema's.
#include "app/sim/scene_file.hpp"

#include <gtest/gtest.h>

#include <string>

#include "platform/atomic_file.hpp"
#include "tests/unit/generated_section.hpp"

namespace fabmark::sim {
namespace {

class SceneFile : public ::testing::Test {
 protected:
  // A file of this test's own: CTest runs the tests of this fixture side by side.
  static std::string path() {
    return ::testing::TempDir() + "fabmark_scene_" + ::testing::UnitTest::GetInstance()->current_test_info()->name() +
           ".yaml";
  }
  // Reads `text` as the scene file at path().
  Result<Scene> read(const std::string& text) {
    if (Status s = write_file_atomic(path(), text); !s) return s;
    return read_scene(path(), rig_);
  }
  rig::VirtualWorld rig_ = rig::VirtualWorld::paper_default();
};

TEST_F(SceneFile, AWholeSceneIsReadWithEveryValue) {
  const auto s = read(
      "object: cone\nappearance: covering\ntrajectory:\n  centre_t: [10, -20, 600]\n"
      "  centre_rotation: [0, 0, 0]\n  amplitude_mm: [40, 10, 20]\n  period_s: 4\n"
      "  spin_rad_per_s: 0.5\n  wobble_rad: 0.1\n");
  ASSERT_TRUE(s.is_ok()) << s.status().c_str();
  EXPECT_EQ(s->appearance, markers::Appearance::covering);
  EXPECT_EQ(s->layout.markers.size(), 17u);  // the cone's test layout
  EXPECT_EQ(s->trajectory.centre.t, Eigen::Vector3d(10, -20, 600));
  EXPECT_TRUE(s->trajectory.centre.R.isIdentity(1e-12));
  EXPECT_EQ(s->trajectory.amplitude_mm, Eigen::Vector3d(40, 10, 20));
  EXPECT_EQ(s->trajectory.period_s, 4.0);
  EXPECT_EQ(s->trajectory.spin_rad_per_s, 0.5);
  EXPECT_EQ(s->trajectory.wobble_rad, 0.1);
}

TEST_F(SceneFile, AnOccluderIsReadWithItsDefaultsAndNoneWithoutOne) {
  const auto s = read("object: cone\noccluder:\n  from: [0, -300, 350]\n  to: [0, 20, 350]\n  sweep_mm: [80, 0, 0]\n");
  ASSERT_TRUE(s.is_ok()) << s.status().c_str();
  ASSERT_TRUE(s->occluder.has_value());
  EXPECT_EQ(s->occluder->from_left, Eigen::Vector3d(0, -300, 350));
  EXPECT_EQ(s->occluder->to_left, Eigen::Vector3d(0, 20, 350));
  EXPECT_EQ(s->occluder->sweep_mm, Eigen::Vector3d(80, 0, 0));
  EXPECT_EQ(s->occluder->radius_mm, 18.0);  // the schema's defaults
  EXPECT_EQ(s->occluder->period_s, 4.0);
  const auto none = read("object: cone\n");
  ASSERT_TRUE(none.is_ok()) << none.status().c_str();
  EXPECT_FALSE(none->occluder.has_value());
}

TEST_F(SceneFile, AnEmptyMapIsTheDefaultScene) {
  const auto s = read("object: cone\n");
  ASSERT_TRUE(s.is_ok()) << s.status().c_str();
  const auto d = default_scene(rig_);
  ASSERT_TRUE(d.is_ok());
  EXPECT_LT((s->trajectory.centre.t - d->trajectory.centre.t).norm(), 1e-9);
  EXPECT_EQ(s->trajectory.period_s, 8.0);
  EXPECT_EQ(s->appearance, markers::Appearance::naive);
}

TEST_F(SceneFile, WrongKeysTypesAndRangesAreRefusedNamingTheKey) {
  const std::string at = path() + ": ";
  struct Case {
    const char* text;
    std::string message;
  };
  const Case cases[] = {
      {"objct: cone\n", "objct: unknown key; did you mean 'object'?"},
      {"trajectory:\n  period: 4\n", "trajectory/period: unknown key; did you mean 'period_s'?"},
      {"trajectory:\n  period_s: 0\n", "trajectory/period_s: 0 is outside 0.01 to 3600"},
      {"trajectory:\n  spin_rad_per_s: abc\n", "trajectory/spin_rad_per_s: expected a number from -100 to 100"},
      {"trajectory:\n  amplitude_mm: [1, -2, 3]\n", "trajectory/amplitude_mm: element 1, -2, is outside 0 to 1000"},
      {"trajectory:\n  centre_t: [1, 2]\n", "trajectory/centre_t: expected a 1x3 matrix (3 numbers)"},
      {"appearance: glossy\n", "appearance: 'glossy': expected naive, smoothing or covering"},
      {"occluder:\n  to: [0, 0, 300]\n", "occluder/from: missing (a 1x3 matrix)"},
      {"occluder:\n  from: [0, 0, 300]\n  to: [0, 0, 400]\n  radius_mm: 0.5\n",
       "occluder/radius_mm: 0.5 is outside 1 to 200"},
      {"occluder:\n  from: [0, 0, 300]\n  to: [0, 0, 400]\n  radius_nm: 5\n",
       "occluder/radius_nm: unknown key; did you mean 'radius_mm'?"},
  };
  for (const Case& c : cases) {
    const auto s = read(c.text);
    ASSERT_FALSE(s.is_ok()) << c.text;
    EXPECT_EQ(s.status().c_str(), at + c.message) << c.text;
  }
}

TEST_F(SceneFile, TheReadmeTableIsTheSchemas) {
  testing::expect_generated_table("app/sim/README.md", "scene file", "app/sim/scene_file.cpp",
                                  yaml::key_table(scene_file_keys()));
}

}  // namespace
}  // namespace fabmark::sim
