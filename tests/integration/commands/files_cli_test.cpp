// SPDX-License-Identifier: MIT
// The file and command-line classes of issue #23 as a user meets them: a FIFO as
// an input (must be refused at once, never waited on: each run has a deadline),
// a device node or a FIFO as an output, the wrong extension, an existing report
// folder, repeated and out-of-range options.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/geometry/mesh_io.hpp"
#include "app/geometry/primitives.hpp"
#include "platform/atomic_file.hpp"
#include "tests/integration/command_run.hpp"

namespace fabmark {
namespace {

using testing::run_fabmark;
using testing::ScratchDir;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(FilesCli, AFifoAsAnInputIsRefusedWithoutBlocking) {
  ScratchDir tmp("fabmark_fifo_in_");
  const std::string fifo = tmp.path("in.ply");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string refused = fifo + ": is a FIFO; fabmark reads only regular files";
  auto r = testing::run_fabmark_within(20, "mesh info " + fifo);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "fabmark mesh: " + refused)) << r.out;
  r = testing::run_fabmark_within(20, "layout info " + fifo);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "fabmark layout: " + refused)) << r.out;
  // pose reads the layout and both images: each must come back at once.
  r = testing::run_fabmark_within(20, "pose --rig perfect --layout " + fifo + " --left " + fifo + " --right " + fifo);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "fabmark pose: " + refused)) << r.out;
  const std::string image = tmp.path("in.png");
  ASSERT_EQ(::mkfifo(image.c_str(), 0600), 0);
  ASSERT_EQ(run_fabmark("layout spread --object cone --markers 8 -o " + tmp.path("l.yaml")).status, 0);
  r = testing::run_fabmark_within(
      20, "pose --rig perfect --layout " + tmp.path("l.yaml") + " --left " + image + " --right " + image);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "fabmark pose: " + image + ": is a FIFO; fabmark reads only regular files")) << r.out;
  r = testing::run_fabmark_within(20, "run --rig " + fifo + " --out " + tmp.path("report"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, refused)) << r.out;
}

TEST(FilesCli, MeshConvertWritesTheFormatItsExtensionNames) {
  ScratchDir tmp("fabmark_convert_");
  const geometry::TriangleMesh cone = geometry::make_cone();
  auto r = run_fabmark("mesh convert cone " + tmp.path("out.stl"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(*read_file(tmp.path("out.stl")), geometry::encode_stl(cone));  // binary STL, byte for byte
  r = run_fabmark("mesh convert cone " + tmp.path("out.OBJ"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(read_file(tmp.path("out.OBJ"))->rfind("# written by fabmark\n", 0), 0u);
  r = run_fabmark("mesh convert cone " + tmp.path("out.Ply"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(read_file(tmp.path("out.Ply"))->rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
}

TEST(FilesCli, MeshConvertRefusesAnUnknownFormatOrASpecialFileBeforeAnyWork) {
  ScratchDir tmp("fabmark_convert_bad_");
  struct Case {
    std::string out;
    std::string message;
  };
  const std::string fifo = tmp.path("fifo.ply");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const Case cases[] = {
      {tmp.path("out.txt"), "fabmark mesh: " + tmp.path("out.txt") +
                                ": unknown mesh type '.txt'; fabmark writes meshes as .ply, .obj or .stl\n"},
      {tmp.path("out"),
       "fabmark mesh: " + tmp.path("out") + ": no file extension; fabmark writes meshes as .ply, .obj or .stl\n"},
      {fifo, "fabmark mesh: " + fifo + ": is a FIFO; fabmark replaces only regular files\n"},
      {tmp.path("no/such/out.ply"),
       "fabmark mesh: " + tmp.path("no/such/out.ply") + ": the folder " + tmp.path("no/such") + " does not exist\n"},
  };
  for (const auto& c : cases) {
    // The input does not exist: a refusal of the output proves it came first.
    const auto r = run_fabmark("mesh convert " + tmp.path("missing.ply") + " " + c.out);
    EXPECT_EQ(r.status, 2) << c.out << r.out;
    EXPECT_EQ(r.out, c.message) << c.out;
  }
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));  // still a FIFO
  EXPECT_FALSE(std::filesystem::exists(tmp.path("out.txt")));
}

TEST(FilesCli, ADeviceNodeAsAnOutputIsRefused) {
  ScratchDir tmp("fabmark_devnode_");
  const auto r = run_fabmark("layout spread --object cone --markers 8 -o /dev/null");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out, "fabmark layout: /dev/null: is a character device; fabmark replaces only regular files\n");
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

// The rig file's folder is checked before the images are read: the message names
// the missing folder, not the (also missing) images or captures behind it.
TEST(FilesCli, CalibrateChecksItsOutputBeforeTheWork) {
  ScratchDir tmp("fabmark_calibrate_out_");
  const std::string out = tmp.path("no_such_folder") + "/rig.yaml";
  const auto r = run_fabmark("calibrate --board 9x6 --square 25 -o " + out + " --left " + tmp.path("a.png") +
                             " --right " + tmp.path("b.png"));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("no_such_folder does not exist"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("a.png"), std::string::npos) << r.out;
  const auto p = run_fabmark("calibrate projector --board 9x7 --projector 1024x768 --rig " + tmp.path("in.yaml") +
                             " -o " + out + " " + tmp.path("captures"));
  EXPECT_EQ(p.status, 1);
  EXPECT_NE(p.out.find("no_such_folder does not exist"), std::string::npos) << p.out;
  EXPECT_EQ(p.out.find("in.yaml"), std::string::npos) << p.out;
}

TEST(FilesCli, RunRefusesAnExistingReportFolderUnlessForced) {
  ScratchDir tmp("fabmark_run_out_");
  const std::string dir = tmp.path("report");
  std::filesystem::create_directories(dir);
  { std::ofstream(dir + "/summary.txt") << "an earlier run\n"; }
  auto r = run_fabmark("run --seconds 0.5 --rate 20 --out " + dir);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out, "fabmark run: " + dir +
                       ": the report folder exists and is not empty (it holds summary.txt); give --force to replace "
                       "its files, or name a new folder\n");
  EXPECT_EQ(*read_file(dir + "/summary.txt"), "an earlier run\n");
  r = run_fabmark("run --seconds 0.5 --rate 20 --out " + dir + "/summary.txt");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out, "fabmark run: " + dir + "/summary.txt: is a regular file, not a report folder\n");
  r = run_fabmark("run --seconds 0.5 --rate 20 --json --force --out " + dir, false);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(*read_file(dir + "/summary.txt"), "an earlier run\n");
}

// Every command that writes a report folder refuses an earlier one before its work
// (seconds to minutes of it) unless --force, and leaves the earlier files alone.
TEST(FilesCli, ReportFoldersAreNeverReplacedUnaskedAndAreCheckedBeforeTheWork) {
  ScratchDir tmp("fabmark_report_out_");
  const std::string dir = tmp.path("earlier");
  std::filesystem::create_directories(dir);
  { std::ofstream(dir + "/notes.txt") << "keep me\n"; }
  const std::string refused =
      dir +
      ": the report folder exists and is not empty (it holds notes.txt); give --force to replace its files, "
      "or name a new folder";
  const std::string layout = tmp.path("cone.yaml");
  ASSERT_EQ(run_fabmark("layout spread --object cone --markers 8 --size 12 -o " + layout).status, 0);
  for (const std::string& command :
       {"sim render --frames 1 --out " + dir, "eval compensation --iterations 2 --out " + dir,
        "eval calibration --views 5 --out " + dir,
        "export --object cone --layout " + layout + " --appearance naive --printer fullcolour -o " + dir,
        "eval pose --quick --dump " + dir}) {
    const auto r = run_fabmark(command);
    EXPECT_EQ(r.status, 1) << command << ": " << r.out;
    EXPECT_TRUE(has(r.out, refused)) << command << ": " << r.out;
    EXPECT_EQ(*read_file(dir + "/notes.txt"), "keep me\n") << command;
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1) << command;
  }
  // A plot into a folder that does not exist: refused before the tracking.
  const auto p = run_fabmark("eval pose --quick --plot " + tmp.path("no_such_folder") + "/pose.png");
  EXPECT_EQ(p.status, 1) << p.out;
  EXPECT_TRUE(has(p.out, "no_such_folder does not exist")) << p.out;
  EXPECT_FALSE(has(p.out, "pose 1/")) << p.out;  // no progress line: nothing was tracked
  // --force: the folder is used, the earlier file stays beside the new ones.
  const auto f = run_fabmark("sim render --frames 1 --force --out " + dir);
  EXPECT_EQ(f.status, 0) << f.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/0000_ir_left.png"));
  EXPECT_EQ(*read_file(dir + "/notes.txt"), "keep me\n");
}

TEST(FilesCli, OptionsAreRefusedWhenRepeatedOutOfRangeOrNotABoolean) {
  struct Case {
    std::string args;
    std::string message;
  };
  const Case cases[] = {
      {"run --rate -5", "fabmark run: --rate -5: expected a number from 1 to 1000\n"},
      {"run --rate 0", "fabmark run: --rate 0: expected a number from 1 to 1000\n"},
      {"run --seconds 1 --seconds 2", "fabmark run: --seconds given more than once: give it once\n"},
      {"run --json=maybe", "fabmark run: --json=maybe: expected true, false, 1 or 0 (or --json alone)\n"},
      {"pose --left a.png --left b.png", "fabmark pose: --left given more than once: give it once\n"},
  };
  for (const auto& c : cases) {
    const auto r = run_fabmark(c.args);
    EXPECT_EQ(r.status, 2) << c.args << r.out;
    EXPECT_TRUE(r.out.rfind(c.message, 0) == 0) << c.args << " -> " << r.out;
  }
}

}  // namespace
}  // namespace fabmark
