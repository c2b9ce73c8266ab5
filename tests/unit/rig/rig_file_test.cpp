// SPDX-License-Identifier: MIT
// Rig files: round trip of every section, version 1 files, and a message naming
// the key for each kind of damage.
#include "app/rig/rig_file.hpp"
#include "app/rig/yaml_file.hpp"
#include "platform/atomic_file.hpp"
#include "tests/unit/generated_section.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

namespace fabmark::rig {
namespace {

RigFile sample_rig() {
  RigFile rig;
  rig.square_size = 25;
  rig.stereo_rms = 0.42;
  CameraBlock left;
  left.camera.fx = 536.1;
  left.camera.fy = 536.0;
  left.camera.cx = 342.3;
  left.camera.cy = 235.5;
  left.camera.width = 640;
  left.camera.height = 480;
  left.camera.distortion = {-0.26, -0.05, 0.0018, -0.0003, 0.25};
  left.rms = 0.41;
  left.views = 13;
  left.pose_calibrated = true;
  rig.ir_left = left;
  CameraBlock right = left;
  right.camera.fx = 542.3;
  right.from_ir_left.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(0.0003, 0.0035, -0.0041));
  right.from_ir_left.t = Eigen::Vector3d(-83.6, 1.04, 1.3);
  rig.ir_right = right;
  return rig;
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(RigFile, RoundTripKeepsEveryValue) {
  const std::string path = ::testing::TempDir() + "/rig_round_trip.yaml";
  const RigFile rig = sample_rig();
  ASSERT_TRUE(write_rig_file(path, rig).is_ok());
  const auto back = read_rig_file(path);
  ASSERT_TRUE(back.is_ok()) << back.status().message();
  ASSERT_TRUE(back->ir_left && back->ir_right);
  EXPECT_FALSE(back->rgb);
  EXPECT_EQ(back->square_size, 25);
  EXPECT_EQ(back->stereo_rms, 0.42);
  const auto& a = rig.ir_right->camera;
  const auto& b = back->ir_right->camera;
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.cy, b.cy);
  EXPECT_EQ(a.distortion.k3, b.distortion.k3);
  EXPECT_EQ(a.width, b.width);
  EXPECT_LT((rig.ir_right->from_ir_left.R - back->ir_right->from_ir_left.R).norm(), 1e-15);
  EXPECT_EQ(rig.ir_right->from_ir_left.t, back->ir_right->from_ir_left.t);
  EXPECT_EQ(back->ir_left->views, 13);
  EXPECT_TRUE(back->ir_left->pose_calibrated);
}

TEST(RigFile, ErrorsNameTheFileAndTheKey) {
  const auto text = format_rig_file(sample_rig());
  ASSERT_TRUE(text.is_ok());
  struct Case {
    std::string text;
    std::string expect;
  };
  const std::string k = "   camera_matrix: !!opencv-matrix\n      rows: 3";
  const Case cases[] = {
      {replace(*text, "fabmark_rig_version: 2", "fabmark_rig_version: 7"), "rig.yaml: fabmark_rig_version: 7 is newer"},
      {replace(*text, k, "   camera_matrix_typo: !!opencv-matrix\n      rows: 3"),
       "ir_left/camera_matrix_typo: unknown key; did you mean 'camera_matrix'?"},
      {replace(*text, "image_size: [ 640, 480 ]", "image_size: [ 640 ]"), "ir_left/image_size"},
      {replace(*text, "dt: d\n      data: [ 5.361", "dt: d\n      data: [ -5.361"), "ir_left/camera_matrix"},
      {replace(*text, "data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]", "data: [ 2., 0., 0., 0., 1., 0., 0., 0., 1. ]"),
       "ir_left/R: expected a rotation matrix"},
      {replace(*text, "      rows: 5\n      cols: 1", "      rows: 4\n      cols: 1"),
       "ir_left/distortion_coefficients"},
      {"%YAML:1.0\n---\nfabmark_rig_version: 2\n", "no camera block"},
      {"this: [is: not, yaml", "rig.yaml"},
  };
  for (const auto& c : cases) {
    const auto r = parse_rig_file(c.text, "rig.yaml");
    ASSERT_FALSE(r.is_ok()) << c.expect;
    EXPECT_NE(r.status().message().find(c.expect), std::string::npos) << r.status().message();
  }
}

// Found by fuzz_rig_reader: OpenCV allocates rows x cols of an !!opencv-matrix
// before it reads the data, so a lying header asked for 80 GB.
TEST(RigFile, AMatrixHeaderThatLiesIsRefusedBeforeOpenCvAllocatesIt) {
  const auto text = format_rig_file(sample_rig());
  ASSERT_TRUE(text.is_ok());
  for (const char* cols : {"cols: 2000000000", "cols: -1", "cols: x1"}) {
    const auto r =
        parse_rig_file(replace(*text, "   camera_matrix: !!opencv-matrix\n      rows: 3\n      cols: 3",
                               std::string("   camera_matrix: !!opencv-matrix\n      rows: 3\n      ") + cols),
                       "rig.yaml");
    EXPECT_EQ(r.status().message(), "rig.yaml: ir_left/camera_matrix: expected a 3x3 matrix (9 numbers)") << cols;
  }
  // The data must have rows x cols values, and one channel.
  const auto r = parse_rig_file(
      replace(*text, "      rows: 5\n      cols: 1\n      dt: d", "      rows: 5\n      cols: 1\n      dt: \"2d\""),
      "rig.yaml");
  EXPECT_EQ(r.status().message(), "rig.yaml: ir_left/distortion_coefficients: expected a 1x5 matrix (5 numbers)");
}

// Found by fuzz_rig_reader: bytes on which OpenCV's YAML parser throws a
// std::length_error, not a cv::Exception; it used to end the process.
TEST(RigFile, AFileOpenCvsParserThrowsOnGetsAMessage) {
  auto bytes = read_file(FABMARK_TEST_DATA "/../fuzz/regressions/rig/opencv_parser_length_error");
  ASSERT_TRUE(bytes.is_ok()) << bytes.status().c_str();
  // Its comment holds bytes that are not UTF-8: refused as not text before OpenCV
  // sees it (parse_yaml also catches what OpenCV throws, for what is text).
  EXPECT_EQ(parse_rig_file(*bytes, "rig.yaml").status().message(),
            "rig.yaml: line 13: not text (a control character or a byte that is not UTF-8)");
}

// Found by fuzz_layout_reader and fuzz_daemon_config_reader: OpenCV's parser loops
// for ever on some binary bytes after '---'; text that is not text is refused first.
TEST(RigFile, BytesThatAreNotTextAreRefusedWithTheirLine) {
  EXPECT_EQ(yaml::first_non_text_line("a: 1\nb: \xff\n"), 2u);
  EXPECT_EQ(yaml::first_non_text_line("a: 1\nb: x\x01\n"), 2u);
  EXPECT_EQ(yaml::first_non_text_line("a: caf\xc3\xa9\r\n\tb: 1\n"), 0u);  // UTF-8, CR and tab are text
  EXPECT_EQ(yaml::first_non_text_line("a: caf\xc3"), 1u);                  // a sequence cut short
  EXPECT_EQ(parse_rig_file("fabmark_rig_version: 2\n---\xff\xff\n", "rig.yaml").status().message(),
            "rig.yaml: line 2: not text (a control character or a byte that is not UTF-8)");
}

// Found by fuzz_rig_reader: a block given as a number or a list (not a map) made
// OpenCV assert (throw) at the first key looked up below it.
TEST(RigFile, ABlockThatIsNotAMapIsRefusedNotThrown) {
  EXPECT_EQ(parse_rig_file("fabmark_rig_version: 2\nir_left: 5\n", "rig.yaml").status().message(),
            "rig.yaml: ir_left/image_size: missing (a 1x2 matrix)");
  EXPECT_EQ(parse_rig_file("fabmark_rig_version: 2\nir_left: [1, 2]\n", "rig.yaml").status().message(),
            "rig.yaml: ir_left/image_size: missing (a 1x2 matrix)");
}

// Found by fuzz_rig_reader: OpenCV 4.6's YAML parser loops for ever on a '%'
// directive that is not on the first line. Parsed in a child process with a
// deadline, so that should the refusal regress the test fails instead of hanging.
TEST(RigFile, AMisplacedDirectiveIsRefusedBeforeOpenCvLoopsOnIt) {
  const char* const expect = "rig.yaml: line 1: a '%' directive is allowed on the first line only";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const auto r = parse_rig_file("  %YAML:1.0\n---\n      -", "rig.yaml");
    ::_exit(r.status().message() == expect ? 0 : 1);
  }
  int status = 0;
  pid_t done = 0;
  for (int i = 0; i < 100 && done == 0; ++i) {  // 10 s
    done = ::waitpid(child, &status, WNOHANG);
    if (done == 0) ::usleep(100'000);
  }
  if (done == 0) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
  }
  EXPECT_NE(done, 0) << "the parser did not return within 10 s";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the message is not: " << expect;
  EXPECT_EQ(parse_rig_file("fabmark_rig_version: 2\n%TAG x\n", "rig.yaml").status().message(),
            "rig.yaml: line 2: a '%' directive is allowed on the first line only");
}

// Found by fuzz_rig_reader in CI: OpenCV 4.6's YAML parser loops for ever on an
// indented map line, then a line with "---" after other characters, then a '#'.
// parse_yaml runs the parser in a child under a deadline first, so the file is a
// parse error naming it (should that guard regress, this test hangs until CTest's
// timeout fails it).
TEST(RigFile, TextOpenCvsParserLoopsOnIsAnErrorAfterTheDeadline) {
  const auto r = parse_rig_file("%YAML:1.0\n---\n a: x\n1---\n#", "rig.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_EQ(r.status().code(), ErrorCode::parse_error);
  EXPECT_EQ(r.status().message().substr(0, 65), "rig.yaml: OpenCV's YAML parser did not finish within 2.0 s on thi");
  // The same text without the comment parses (to a file that is not a rig): the
  // deadline refuses only what does not end.
  EXPECT_NE(parse_rig_file("%YAML:1.0\n---\n a: x\n1---\n", "rig.yaml").status().message().find("rig.yaml: "),
            std::string_view::npos);
  EXPECT_EQ(parse_rig_file("%YAML:1.0\n---\n a: x\n1---\n", "rig.yaml").status().message().find("did not finish"),
            std::string_view::npos);
}

TEST(RigFile, MissingFileAndEmptyRigAreErrors) {
  EXPECT_FALSE(read_rig_file(::testing::TempDir() + "/no_such_rig.yaml").is_ok());
  const std::string path = ::testing::TempDir() + "/empty_rig.yaml";
  EXPECT_FALSE(write_rig_file(path, RigFile{}).is_ok());
  EXPECT_FALSE(std::filesystem::exists(path));
}

// Every section of a version-2 file survives a write and a read.
TEST(RigFile, DevicesProjectorRadiometryAndVirtualRoundTrip) {
  RigFile rig = sample_rig();
  rig.projector = ProjectorBlock{ProjectorModel::pinhole, rig.ir_left->camera, rig.ir_right->from_ir_left, 0.37,
                                 "rig.pixel_map.bin"};
  rig.projector->camera.distortion.k1 = 0.02;
  rig.radiometry = RadiometryBlock{Eigen::Matrix3d::Identity() * 0.8, Eigen::Vector3d(0.01, 0.02, 0.03), 950,
                                   Eigen::Vector3d(2.2, 2.1, 2.3), "maps/rig.colour_mixing.bin"};
  RigDevices d;
  d.ir_left = CameraDevice{"/dev/v4l/by-path/pci-0000:00:14.0-usb-0:1:1.0-video-index0",
                           "",
                           "",
                           -1,
                           {1280, 960, hal::PixelFormat::y12, 1.0 / 120},
                           6,
                           800,
                           4};
  d.ir_right = CameraDevice{"", "IR cam B",   "usb-0000:00:14.0-2", 1, {1280, 960, hal::PixelFormat::grey, 1.0 / 120},
                            4,  std::nullopt, std::nullopt};
  d.rgb = CameraDevice{"/dev/video4", "", "", -1, {1280, 960, hal::PixelFormat::yuyv, 1.0 / 30}, 4, {}, {}};
  d.strobe = StrobeDevice{"fabmark-gpio", "ir-strobe", -1, true, "cam-trigger", -1, TriggerMode::external, 1.5, 0.25};
  d.projector = ProjectorDevice{"/dev/dri/card1", "HDMI-A-1", 1280, 800, 120, 3, false};
  rig.devices = d;
  rig.virtual_world = VirtualWorld::paper_default();
  rig.virtual_world->ir_ambient = 0.07;
  const std::string path = ::testing::TempDir() + "/rig_all_sections.yaml";
  ASSERT_TRUE(write_rig_file(path, rig).is_ok());
  const auto back = read_rig_file(path);
  ASSERT_TRUE(back.is_ok()) << back.status().message();
  EXPECT_EQ(back->read_version, 2);
  ASSERT_TRUE(back->projector && back->radiometry && back->devices && back->virtual_world);
  EXPECT_EQ(back->projector->model, ProjectorModel::pinhole);
  EXPECT_EQ(back->projector->camera.distortion.k1, 0.02);
  EXPECT_EQ(back->projector->rms, 0.37);
  EXPECT_EQ(back->projector->from_ir_left.t, rig.ir_right->from_ir_left.t);
  EXPECT_EQ(back->radiometry->E, rig.radiometry->E);
  EXPECT_EQ(back->radiometry->reference_distance_mm, 950);
  EXPECT_EQ(back->radiometry->gamma, Eigen::Vector3d(2.2, 2.1, 2.3));
  // The per-pixel files it names, and where they are opened: beside the rig file.
  EXPECT_EQ(back->projector->pixel_map, "rig.pixel_map.bin");
  EXPECT_EQ(back->radiometry->colour_mixing, "maps/rig.colour_mixing.bin");
  EXPECT_EQ(rig_relative_path(*back, back->radiometry->colour_mixing),
            ::testing::TempDir() + "/maps/rig.colour_mixing.bin");
  const RigDevices& b = *back->devices;
  ASSERT_TRUE(b.ir_left && b.ir_right && b.rgb && b.strobe && b.projector);
  EXPECT_EQ(b.ir_left->path, d.ir_left->path);
  EXPECT_EQ(b.ir_left->mode.format, hal::PixelFormat::y12);
  EXPECT_EQ(b.ir_left->buffers, 6);
  EXPECT_EQ(b.ir_left->exposure_us, 800);
  EXPECT_EQ(b.ir_left->gain, 4);
  EXPECT_DOUBLE_EQ(b.ir_left->mode.frame_interval_s, 1.0 / 120);
  EXPECT_EQ(b.ir_right->card, "IR cam B");
  EXPECT_EQ(b.ir_right->bus_info, "usb-0000:00:14.0-2");
  EXPECT_EQ(b.ir_right->input, 1);
  EXPECT_FALSE(b.ir_right->exposure_us);
  EXPECT_EQ(b.rgb->mode.format, hal::PixelFormat::yuyv);
  EXPECT_EQ(b.strobe->trigger_mode, TriggerMode::external);
  EXPECT_TRUE(b.strobe->active_low);
  EXPECT_EQ(b.strobe->width_ms, 1.5);
  EXPECT_EQ(b.projector->connector, "HDMI-A-1");
  EXPECT_EQ(b.projector->buffers, 3);
  EXPECT_FALSE(b.projector->atomic);
  EXPECT_EQ(back->virtual_world->ir_ambient, 0.07);
  EXPECT_EQ(back->virtual_world->ir_sources.size(), 2u);
}

// A version-1 file (the simulator's writer before the one rig file) is read: the
// simulator's top-level keys become the virtual world, the projector is coaxial.
TEST(RigFile, VersionOneFileIsRead) {
  const std::string v1 =
      "%YAML:1.0\n---\nfabmark_rig_version: 1\nsquare_size: 1.\n"
      "ir_left:\n  camera_matrix: [1800, 0, 639.5, 0, 1800, 479.5, 0, 0, 1]\n  distortion_coefficients: [0, 0, 0, 0, "
      "0]\n"
      "  image_size: [1280, 960]\n  R: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n  T: [0, 0, 0]\n  pose_calibrated: 1\n"
      "ir_right:\n  camera_matrix: [1790, 0, 641, 0, 1790, 478, 0, 0, 1]\n  distortion_coefficients: [0, 0, 0, 0, 0]\n"
      "  image_size: [1280, 960]\n  R: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n  T: [-200, 0, 0]\n  pose_calibrated: 1\n"
      "projector:\n  camera_matrix: [3100, 0, 639.5, 0, 3100, 399.5, 0, 0, 1]\n  image_size: [1280, 800]\n"
      "ir_ambient: 0.05\nframe_rate_hz: 90\n";
  const auto r = parse_rig_file(v1, "old.yaml");
  ASSERT_TRUE(r.is_ok()) << r.status().message();
  EXPECT_EQ(r->read_version, 1);
  ASSERT_TRUE(r->projector && r->virtual_world);
  EXPECT_EQ(r->projector->model, ProjectorModel::coaxial);
  EXPECT_EQ(r->projector->camera.fx, 3100);
  EXPECT_EQ(r->virtual_world->ir_ambient, 0.05);
  EXPECT_EQ(r->virtual_world->frame_rate_hz, 90);
  // The world's cameras are the file's (the perfect calibration of version 1).
  EXPECT_EQ(r->virtual_world->ir.right.fx, 1790);
  EXPECT_EQ(r->virtual_world->projector.fx, 3100);
  EXPECT_EQ(r->virtual_world->ir.right_from_left.t, Eigen::Vector3d(-200, 0, 0));
}

// Values no physical rig has are refused with the reason (issue: reliability).
TEST(RigFile, PhysicallyImpossibleValuesAreRefused) {
  const auto text = format_rig_file(sample_rig());
  ASSERT_TRUE(text.is_ok());
  struct Case {
    std::string text;
    std::string expect;
  };
  const std::string k = "data: [ 5.3610000000000002e+02, 0., 3.4230000000000001e+02, 0.,";
  const Case cases[] = {
      {replace(*text, k, "data: [ 5.3610000000000002e+02, 500., 3.4230000000000001e+02, 0.,"), "zero skew"},
      {replace(*text, k, "data: [ 1e-300, 0., 3.4230000000000001e+02, 0.,"), "focal length"},
      {replace(*text, k, "data: [ 1e300, 0., 3.4230000000000001e+02, 0.,"), "focal length"},
      {replace(*text, k, "data: [ 5.3610000000000002e+02, 0., 1e9, 0.,"), "principal point"},
      {replace(*text, "data: [ -2.6000000000000001e-01,", "data: [ 1e6,"), "distortion_coefficients"},
      {replace(*text, "data: [ -8.3599999999999994e+01,", "data: [ .nan,"), "ir_right/T"},
      {replace(*text, "data: [ -8.3599999999999994e+01, 1.0400000000000000e+00,\n          1.3000000000000000e+00 ]",
               "data: [ 0., 0., 0. ]"),
       "zero baseline"},
      {replace(*text, "fabmark_rig_version: 2", "fabmark_rig_verison: 2"), "fabmark_rig_version: missing"},
      {replace(*text, "square_size: 25.", "squaresize: 25.\nfabmark: 1"), "did you mean 'square_size'"},
      {*text + "devices:\n  ir_left: { path: /dev/video0, width: 640, height: 480, format: MJPG }\n",
       "devices/ir_left/format: 'MJPG'"},
      {*text + "devices:\n  ir_left: { width: 640, height: 480 }\n", "devices/ir_left/path: missing"},
      {*text + "devices:\n  projector: { atomic: maybe }\n", "devices/projector/atomic: expected 0 or 1"},
      {*text + "devices:\n  strobe: { line: x, trigger_mode: external }\n", "external needs trigger_line"},
      {*text + "projector: { model: fisheye }\n", "projector/model: 'fisheye'"},
      {"", "the file is empty"},
  };
  for (const auto& c : cases) {
    const auto r = parse_rig_file(c.text, "rig.yaml");
    ASSERT_FALSE(r.is_ok()) << c.expect;
    EXPECT_NE(r.status().message().find(c.expect), std::string::npos) << r.status().message();
  }
}

// The README's table of the calibrated part's keys is the reader's schema.
TEST(RigFile, TheReadmeTableIsTheSchemas) {
  testing::expect_generated_table("app/rig/README.md", "rig file", "app/rig/rig_file.cpp",
                                  yaml::key_table(rig_file_keys()));
}

// Every ranged top-level and camera-block number is refused just outside its range,
// naming the key: the reader takes its ranges from the table.
TEST(RigFile, EveryNumberJustOutsideItsRangeIsRefusedNamingTheKey) {
  const auto text = format_rig_file(sample_rig());
  ASSERT_TRUE(text.is_ok());
  int ranged = 0;
  for (const yaml::Key& k : rig_file_keys()) {
    const std::string path = k.path;
    const bool camera = path.rfind("<camera>/", 0) == 0;
    const bool top = path.find('/') == std::string::npos;
    if ((k.type != yaml::KeyType::number && k.type != yaml::KeyType::integer) || !(camera || top)) continue;
    ++ranged;
    const std::string key = camera ? path.substr(9) : path;
    const double step = k.type == yaml::KeyType::integer ? 1 : std::max(1e-9, 1e-6 * (k.range.hi - k.range.lo));
    for (const double v : {k.range.lo - step, k.range.hi + step}) {
      char value[64];
      std::snprintf(value, sizeof value, k.type == yaml::KeyType::integer ? "%.0f" : "%.9g", v);
      // The line of the key in the written file, or a new one, for ir_right or the top.
      std::string edited = *text;
      const std::string where = camera ? "ir_right:\n" : "fabmark_rig_version: 2\n";
      const auto block = edited.find(where);
      ASSERT_NE(block, std::string::npos) << path;
      const auto line = edited.find((camera ? "   " : "") + key + ":", block);
      if (line != std::string::npos && key != "fabmark_rig_version") {
        const auto end = edited.find('\n', line);
        edited.replace(line, end - line, (camera ? "   " : "") + key + ": " + value);
      } else if (key == "fabmark_rig_version") {
        edited.replace(block, where.size(), key + ": " + value + "\n");
      } else {
        edited.insert(block + where.size(), (camera ? "   " : "") + key + ": " + value + "\n");
      }
      const auto r = parse_rig_file(edited, "rig.yaml");
      ASSERT_FALSE(r.is_ok()) << path << " " << value;
      const std::string message = r.status().c_str();
      EXPECT_NE(message.find((camera ? "ir_right/" : "") + key + ": "), std::string::npos) << message;
      EXPECT_NE(message.find("is outside"), std::string::npos) << message;
    }
  }
  // fabmark_rig_version, square_size, the two stereo errors; a camera block's two.
  EXPECT_EQ(ranged, 6);
}

// The README's table of the `devices:` keys is the reader's schema, byte for byte.
TEST(RigDevices, TheReadmeTableIsTheSchemas) {
  testing::expect_generated_table("app/rig/README.md", "devices", "app/rig/rig_devices_io.cpp",
                                  yaml::key_table(rig_devices_keys()));
}

// Every ranged key of `devices:` is refused just outside its range, naming the key
// and the range: the reader takes its ranges from the table.
TEST(RigDevices, EveryNumberJustOutsideItsRangeIsRefusedNamingTheKey) {
  const auto text = format_rig_file(sample_rig());
  ASSERT_TRUE(text.is_ok());
  // The keys a block needs besides the one tried.
  const auto block = [](const std::string& section, const std::string& key, const std::string& value) {
    std::string map = key + ": " + value;
    if (section == "<camera>") {
      for (const char* k : {"path: /dev/video0", "width: 640", "height: 480"})
        if (std::string(k).rfind(key + ":", 0) != 0) map += std::string(", ") + k;
      return "  ir_left: { " + map + " }\n";
    }
    if (section == "strobe" && key != "line") map += ", line: x";
    if (section == "projector" && (key == "width" || key == "height"))
      map += key == "width" ? ", height: 600" : ", width: 800";
    return "  " + section + ": { " + map + " }\n";
  };
  int ranged = 0;
  for (const yaml::Key& k : rig_devices_keys()) {
    if (k.type != yaml::KeyType::number && k.type != yaml::KeyType::integer) continue;
    ++ranged;
    const std::string path = k.path;
    const auto slash = path.find('/');
    const std::string section = path.substr(0, slash), key = path.substr(slash + 1);
    const std::string shown = section == "<camera>" ? "ir_left" : section;
    // Beyond the range by a step the type allows (an integer's 1, a number's 1e-6 of it).
    const double step = k.type == yaml::KeyType::integer ? 1 : std::max(1e-9, 1e-6 * (k.range.hi - k.range.lo));
    for (const double v : {k.range.lo - step, k.range.hi + step}) {
      char value[64];
      std::snprintf(value, sizeof value, k.type == yaml::KeyType::integer ? "%.0f" : "%.9g", v);
      const auto r = parse_rig_file(*text + "devices:\n" + block(section, key, value), "rig.yaml");
      ASSERT_FALSE(r.is_ok()) << path << " " << value;
      const std::string message = r.status().c_str();
      EXPECT_NE(message.find("devices/" + shown + "/" + key + ": "), std::string::npos) << message;
      EXPECT_NE(message.find("is outside"), std::string::npos) << message;
    }
  }
  EXPECT_EQ(ranged, 15);  // 7 per camera block, 4 of the strobe, 4 of the projector
}

// A by-path link as `ls -l /dev/v4l/by-path` prints it, unquoted: the USB port's
// colons would make OpenCV's parser take the rest for a nested key.
TEST(RigDevices, AByPathLinkWithColonsIsReadUnquotedWithACommentAfterIt) {
  const std::string text =
      "fabmark_rig_version: 2\n"
      "devices:\n"
      "   ir_left:\n"
      "      path: /dev/v4l/by-path/platform-fd500000.pcie-pci-0000:01:00.0-usb-0:1.1:1.0-video-index0  # left\n"
      "      width: 1280\n"
      "      height: 800\n"
      "   strobe:\n"
      "      chip: pinctrl-rp1 # the header's\n"
      "      line: GPIO17\n";
  const auto rig = parse_rig_file(text, "hand.yaml");
  ASSERT_TRUE(rig.is_ok()) << rig.status().c_str();
  ASSERT_TRUE(rig->devices && rig->devices->ir_left && rig->devices->strobe);
  EXPECT_EQ(rig->devices->ir_left->path,
            "/dev/v4l/by-path/platform-fd500000.pcie-pci-0000:01:00.0-usb-0:1.1:1.0-video-index0");
  EXPECT_EQ(rig->devices->ir_left->mode.width, 1280);
  EXPECT_EQ(rig->devices->strobe->chip, "pinctrl-rp1");
  EXPECT_EQ(rig->devices->strobe->line, "GPIO17");
}

TEST(RigFile, HandWrittenFileWithoutTheYamlDirectiveIsRead) {
  const auto text = format_rig_file(sample_rig());
  ASSERT_TRUE(text.is_ok());
  ASSERT_EQ(text->rfind("%YAML:1.0\n---\n", 0), 0u);
  const auto r = parse_rig_file(text->substr(std::string("%YAML:1.0\n---\n").size()), "hand.yaml");
  ASSERT_TRUE(r.is_ok()) << r.status().message();
  EXPECT_EQ(r->ir_right->camera.fx, 542.3);
}

TEST(RigFile, ApplianceCalibrationSaysWhatIsMissing) {
  RigFile rig = sample_rig();
  auto c = appliance_calibration(rig, "rig.yaml");
  ASSERT_FALSE(c.is_ok());
  EXPECT_NE(c.status().message().find("no 'projector' block"), std::string::npos) << c.status().message();
  rig.projector = ProjectorBlock{};
  c = appliance_calibration(rig, "rig.yaml");
  ASSERT_FALSE(c.is_ok());
  EXPECT_NE(c.status().message().find("coaxial"), std::string::npos) << c.status().message();
  rig.ir_right->pose_calibrated = false;
  EXPECT_NE(stereo_pair(rig, "rig.yaml").status().message().find("pose_calibrated is 0"), std::string::npos);
}

}  // namespace
}  // namespace fabmark::rig

namespace fabmark::rig {
namespace {

TEST(RigVirtual, TheReadmeTableIsTheSchemas) {
  testing::expect_generated_table("app/sim/README.md", "virtual", "app/rig/virtual_world_io.cpp",
                                  yaml::key_table(rig_virtual_keys()));
}

// Every ranged key of `virtual:` is refused just outside its range, naming the key:
// the paper world's file as `fabmark sim render` writes it, one value edited.
TEST(RigVirtual, EveryNumberJustOutsideItsRangeIsRefusedNamingTheKey) {
  const auto text = format_rig_file(perfect_rig_file(VirtualWorld::paper_default()));
  ASSERT_TRUE(text.is_ok());
  const auto section = text->find("\nvirtual:\n");
  ASSERT_NE(section, std::string::npos);
  int ranged = 0;
  for (const yaml::Key& k : rig_virtual_keys()) {
    if (k.type != yaml::KeyType::number && k.type != yaml::KeyType::integer) continue;
    ++ranged;
    std::string path = k.path;
    if (path.rfind("<sensor>/", 0) == 0) path = "ir_sensor/" + path.substr(9);
    const auto slash = path.find('/');
    const std::string block = slash == std::string::npos ? "" : path.substr(0, slash);
    const std::string leaf = path.substr(slash == std::string::npos ? 0 : slash + 1);
    const double step = k.type == yaml::KeyType::integer ? 1 : std::max(1e-9, 1e-6 * (k.range.hi - k.range.lo));
    for (const double v : {k.range.lo - step, k.range.hi + step}) {
      char value[64];
      std::snprintf(value, sizeof value, k.type == yaml::KeyType::integer ? "%.0f" : "%.9g", v);
      // The key's value in its block (a line of its own, or inside a flow map).
      std::string edited = *text;
      const auto from = block.empty() ? section : edited.find(" " + block + ":", section);
      ASSERT_NE(from, std::string::npos) << path;
      const auto at = edited.find(" " + leaf + ": ", from);
      ASSERT_NE(at, std::string::npos) << path;
      const auto start = at + leaf.size() + 3;
      const auto end = edited.find_first_of(",}\n ", start);
      edited.replace(start, end - start, value);
      const auto r = parse_rig_file(edited, "rig.yaml");
      ASSERT_FALSE(r.is_ok()) << path << " " << value;
      const std::string message = r.status().c_str();
      EXPECT_NE(message.find("rig.yaml: virtual/"), std::string::npos) << message;
      EXPECT_NE(message.find("/" + leaf + ": "), std::string::npos) << message;
      EXPECT_NE(message.find("is outside"), std::string::npos) << message;
    }
  }
  // 6 at the top (ir_sources' intensity among them), 4 of a sensor, 7 of radiometry,
  // 3 of vignetting, 2 of gloss, 2 of the print.
  EXPECT_EQ(ranged, 24);
}

TEST(RigVirtual, AnUnknownKeyIsRefusedWithTheNearestName) {
  const auto text = format_rig_file(perfect_rig_file(VirtualWorld::paper_default()));
  ASSERT_TRUE(text.is_ok());
  std::string edited = *text;
  const auto at = edited.find(" ir_ambient:", edited.find("\nvirtual:\n"));
  ASSERT_NE(at, std::string::npos);
  edited.replace(at, 12, " ir_ambiant:");
  const auto r = parse_rig_file(edited, "rig.yaml");
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(std::string(r.status().c_str()).find("virtual/ir_ambiant: unknown key; did you mean 'ir_ambient'?"),
            std::string::npos)
      << r.status().c_str();
}

}  // namespace
}  // namespace fabmark::rig
