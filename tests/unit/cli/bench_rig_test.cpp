// SPDX-License-Identifier: MIT
// The bench rig file: every key reaches the driver configs; bad fields are named.
#include "app/cli/bench_rig.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>

namespace fabmark::cli {
namespace {

using ::testing::HasSubstr;

class RigFile {
 public:
  explicit RigFile(const std::string& text) {
    char name[] = "/tmp/fabmark-rig-XXXXXX.yaml";
    const int fd = mkstemps(name, 5);
    path_ = name;
    if (fd >= 0) {
      const std::string all = "%YAML:1.0\n" + text;
      EXPECT_EQ(write(fd, all.data(), all.size()), static_cast<ssize_t>(all.size()));
      close(fd);
    }
  }
  ~RigFile() { std::remove(path_.c_str()); }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
};

TEST(BenchRig, ReadsCamerasStrobeAndProjector) {
  RigFile f(
      "cameras:\n"
      "  - { name: ir_left, path: /dev/v4l/by-id/left, width: 1280, height: 800, format: Y10, interval_s: 0.01,"
      " buffers: 6, exposure_us: 2000, gain: 4, input: 1 }\n"
      "  - { name: ir_right, path: /dev/video2 }\n"
      "strobe: { chip: gpiochip1, line: ir-strobe, active_low: 1, trigger_offset: 3, width_ms: 1.5, delay_ms: 0.25 }\n"
      "projector: { card: /dev/dri/card1, connector: HDMI-A-1, width: 1920, height: 1080, refresh_hz: 60,"
      " buffers: 3, atomic: 0 }\n");
  auto rig = load_bench_rig(f.path());
  ASSERT_TRUE(rig) << rig.status().c_str();
  ASSERT_EQ(rig->cameras.size(), 2u);
  const auto& left = rig->cameras[0].config;
  EXPECT_EQ(rig->cameras[0].name, "ir_left");
  EXPECT_EQ(left.path, "/dev/v4l/by-id/left");
  EXPECT_EQ(left.mode.width, 1280);
  EXPECT_EQ(left.mode.format, hal::PixelFormat::y10);
  EXPECT_DOUBLE_EQ(left.mode.frame_interval_s, 0.01);
  EXPECT_EQ(left.buffer_count, 6);
  EXPECT_EQ(left.exposure_us, 2000);
  EXPECT_EQ(left.gain, 4);
  EXPECT_EQ(left.input, 1);
  EXPECT_FALSE(rig->cameras[1].config.exposure_us);
  ASSERT_TRUE(rig->strobe);
  EXPECT_EQ(rig->strobe->strobe.chip, "gpiochip1");
  EXPECT_TRUE(rig->strobe->strobe.active_low);
  ASSERT_TRUE(rig->strobe->trigger);
  EXPECT_EQ(rig->strobe->trigger->offset, 3);
  EXPECT_EQ(rig->strobe->trigger->chip, "gpiochip1");
  EXPECT_EQ(rig->pulse.width_ns, 1'500'000);
  EXPECT_EQ(rig->pulse.delay_ns, 250'000);
  ASSERT_TRUE(rig->projector);
  EXPECT_EQ(rig->projector->connector, "HDMI-A-1");
  EXPECT_EQ(rig->projector->buffers, 3);
  EXPECT_FALSE(rig->projector->allow_atomic);
}

TEST(BenchRig, BadFieldsAreNamed) {
  RigFile format("cameras:\n  - { path: /dev/video0, format: MJPG }\n");
  auto a = load_bench_rig(format.path());
  ASSERT_FALSE(a);
  EXPECT_THAT(a.status().c_str(), HasSubstr("cameras[0].format: expected GREY"));
  EXPECT_THAT(a.status().c_str(), HasSubstr("got 'MJPG'"));

  RigFile buffers("projector: { buffers: 5 }\n");
  auto b = load_bench_rig(buffers.path());
  ASSERT_FALSE(b);
  EXPECT_THAT(b.status().c_str(), HasSubstr("projector.buffers: expected a number in [2, 3], got 5"));

  RigFile no_path("cameras:\n  - { width: 640 }\n");
  EXPECT_THAT(load_bench_rig(no_path.path()).status().c_str(), HasSubstr("cameras[0].path"));

  RigFile empty("other: 1\n");
  EXPECT_EQ(load_bench_rig(empty.path()).status().code(), ErrorCode::invalid_argument);
  EXPECT_EQ(load_bench_rig("/nonexistent/rig.yaml").status().code(), ErrorCode::not_found);
}

}  // namespace
}  // namespace fabmark::cli
