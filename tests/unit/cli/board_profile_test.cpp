// SPDX-License-Identifier: MIT
// The board profile (toolchain/board/) is read by the readers that ship: the
// daemon's config with its thread placement, the rig file with its devices.
#include <gtest/gtest.h>

#include <string>

#include "app/cli/daemon_config.hpp"
#include "app/rig/rig_file.hpp"

namespace fabmark {
namespace {

const std::string kBoard = std::string(FABMARK_TEST_DATA) + "/../../toolchain/board/";

TEST(BoardProfile, TheDaemonConfigPinsEachRealTimeThreadToItsOwnCoreAboveTheHousekeepingOnes) {
  const auto c = cli::read_config(kBoard + "fabmarkd.yaml");
  ASSERT_TRUE(c.is_ok()) << c.status().c_str();
  EXPECT_EQ(c->rig, "/etc/fabmark/rig.yaml");
  EXPECT_EQ(c->layout, "/etc/fabmark/layout.yaml");
  EXPECT_TRUE(c->compensation);
  EXPECT_DOUBLE_EQ(c->rate_hz, 60);
  // fabmarkd-board.conf starts the process on CPUs 0 and 1: the loop's threads are
  // on the other two, one each, the capture thread above the processing one.
  EXPECT_EQ(c->capture_cpu, 2);
  EXPECT_EQ(c->process_cpu, 3);
  EXPECT_GT(c->capture_priority, c->process_priority);
  EXPECT_GT(c->process_priority, 0);
  EXPECT_TRUE(c->control_page);
  EXPECT_EQ(c->control_address, "0.0.0.0");
}

TEST(BoardProfile, TheRigFileNamesEveryDeviceTheLoopOpensAtTheSizesItsBlocksDeclare) {
  const auto rig = rig::read_rig_file(kBoard + "rig.yaml");
  ASSERT_TRUE(rig.is_ok()) << rig.status().c_str();
  ASSERT_TRUE(rig->devices.has_value());
  const rig::RigDevices& d = *rig->devices;
  ASSERT_TRUE(d.ir_left && d.ir_right && d.rgb && d.strobe && d.projector);
  EXPECT_EQ(d.ir_left->mode.width, 1280);
  EXPECT_EQ(d.ir_left->mode.height, 800);
  EXPECT_EQ(d.ir_right->mode.width, 1280);
  // One IR pair per projector frame at 60 Hz.
  EXPECT_NEAR(1.0 / d.ir_left->mode.frame_interval_s, 60.0, 0.01);
  EXPECT_NEAR(d.projector->refresh_hz, 60.0, 1e-9);
  EXPECT_EQ(d.projector->width, 1280);
  EXPECT_EQ(d.projector->height, 720);
  EXPECT_EQ(d.strobe->trigger_mode, rig::TriggerMode::external);
  // The exposure fits inside the strobe pulse: the IR image is lit all the while.
  ASSERT_TRUE(d.ir_left->exposure_us.has_value());
  EXPECT_LE(*d.ir_left->exposure_us, d.strobe->width_ms * 1000.0);
  // Stable names: a USB port's by-path link, never /dev/videoN (renumbered at boot).
  EXPECT_EQ(d.ir_left->path.rfind("/dev/v4l/by-path/", 0), 0u);
  EXPECT_EQ(d.ir_right->path.rfind("/dev/v4l/by-path/", 0), 0u);
  EXPECT_NE(d.ir_left->path, d.ir_right->path);
}

}  // namespace
}  // namespace fabmark
