// SPDX-License-Identifier: MIT
// The control page as fabmarkd serves it on the virtual rig: over the API (curl's
// view), beyond loopback with its token, and in a browser (headless Chromium
// clicking the page as a person would). Each checks the look on the frame path
// itself (/api/status "shown": what the compensation stage took, and from which
// of its frames) and that the daemon still ends with exit 0 on SIGTERM.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "app/image/image_io.hpp"
#include "platform/atomic_file.hpp"
#include "tests/integration/command_run.hpp"
#include "tests/integration/control/devtools_pipe.hpp"
#include "tests/integration/daemon_process.hpp"
#include "tests/unit/control/raw_http.hpp"

namespace fabmark::control {
namespace {

using fabmark::testing::DaemonProcess;
using testing::call;
using testing::Reply;

// The virtual rig's start-up (cached calibration, the world's first frames).
constexpr int kStartSeconds = 120;

double number_after(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  return at == std::string::npos ? NAN : std::atof(json.c_str() + at + key.size() + 4);
}

std::string shown_of(const std::string& status) {
  const auto at = status.find("\"shown\": {");
  return at == std::string::npos ? std::string() : status.substr(at, status.find('}', at) - at + 1);
}

// Polls the status until `ok(shown)` or `seconds` pass; the last status. The
// limits here are for a loaded two-core machine (CTest runs two tests at once);
// each wait ends as soon as its condition holds.
template <typename Ok>
std::string wait_for_shown(int port, const std::string& auth, Ok ok, int seconds = 60) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  std::string last;
  while (std::chrono::steady_clock::now() < until) {
    last = call(port, "GET", "/api/status", "", auth).body;
    if (ok(shown_of(last))) return last;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return last;
}

// Until the loop tracks the object (the virtual rig's first frames), or `seconds`.
std::string wait_for_tracking(int port, const std::string& auth = "", int seconds = 60) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  std::string last;
  while (std::chrono::steady_clock::now() < until) {
    last = call(port, "GET", "/api/status", "", auth).body;
    if (last.find("\"pose\": {\"found\": true, \"state\": \"tracking\"") != std::string::npos &&
        last.find("\"shown\": {") != std::string::npos)
      return last;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return last;
}

std::string write_config(const fabmark::testing::ScratchDir& dir, const std::string& extra) {
  const std::string path = dir.path("fabmarkd.yaml");
  std::ofstream(path) << "rig: virtual\ncompensation: true\ncontrol_page: true\ncontrol_port: 0\ntexture_folder: "
                      << dir.path("textures") << "\n"
                      << extra;
  return path;
}

TEST(ControlPageOnFabmarkd, TheLookChosenOverTheApiIsWhatTheFramePathShows) {
  fabmark::testing::ScratchDir dir("fabmark_control_api_");
  DaemonProcess daemon(write_config(dir, "texture: brick\n"), dir.path("stderr.txt"));
  const int port = daemon.wait_for_port(kStartSeconds);
  ASSERT_GT(port, 0) << daemon.log();
  // The configured look first.
  std::string status = wait_for_tracking(port);
  EXPECT_NE(shown_of(status).find("\"texture\": \"brick\""), std::string::npos) << status;
  const double frames_before = number_after(status, "frames");

  Reply r = call(port, "POST", "/api/look", R"({"texture": "giraffe", "specular": 0.6})");
  ASSERT_EQ(r.status, 200) << r.body;
  status = wait_for_shown(port, "", [](const std::string& s) {
    return s.find("\"texture\": \"giraffe\"") != std::string::npos &&
           s.find("\"specular\": 0.600") != std::string::npos;
  });
  const std::string shown = shown_of(status);
  ASSERT_NE(shown.find("\"texture\": \"giraffe\""), std::string::npos) << status;
  EXPECT_NE(shown.find("\"request\": 1"), std::string::npos) << shown;
  // Taken at a frame after the request (the stage counts its frames from 0, the
  // loop its presented ones; the request came after frames_before were shown).
  EXPECT_GE(number_after(shown, "since_frame"), frames_before) << shown;

  // A picture uploaded, then shown by the name the daemon gave it.
  cv::Mat picture(64, 64, CV_8UC3, cv::Scalar(30, 160, 220));
  auto png = image::encode_image(picture, "png");
  ASSERT_TRUE(png);
  r = call(port, "POST", "/api/textures", *png, "", "image/png");
  ASSERT_EQ(r.status, 201) << r.body;
  const auto name_at = r.body.find("\"name\": \"") + 9;
  const std::string name = r.body.substr(name_at, r.body.find('"', name_at) - name_at);
  EXPECT_TRUE(std::filesystem::is_regular_file(dir.path("textures") + "/" + name)) << name;
  r = call(port, "POST", "/api/look", "{\"texture\": \"" + name + "\", \"compensation\": false}");
  ASSERT_EQ(r.status, 200) << r.body;
  status = wait_for_shown(port, "", [&](const std::string& s) {
    return s.find("\"texture\": \"" + name + "\"") != std::string::npos &&
           s.find("\"compensating\": false") != std::string::npos;
  });
  EXPECT_NE(shown_of(status).find("\"compensating\": false"), std::string::npos) << status;
  r = call(port, "GET", "/api/thumbnails/projector.png");
  EXPECT_EQ(r.status, 200);
  auto thumbnail = image::decode_image(r.body, "projector thumbnail");
  ASSERT_TRUE(thumbnail) << thumbnail.status().c_str();
  EXPECT_EQ(thumbnail->cols, 256);  // the virtual projector's 1280 x 800, a fifth
  EXPECT_EQ(daemon.stop(), 0) << daemon.log();
}

TEST(ControlPageOnFabmarkd, BeyondLoopbackTheTokenIsMadeOncePrintedOnceAndRequired) {
  fabmark::testing::ScratchDir dir("fabmark_control_token_");
  const std::string token_file = dir.path("token");
  const std::string config = write_config(dir, "control_address: 0.0.0.0\ncontrol_token_file: " + token_file + "\n");
  std::string token;
  {
    DaemonProcess daemon(config, dir.path("stderr1.txt"));
    const int port = daemon.wait_for_port(kStartSeconds);
    ASSERT_GT(port, 0) << daemon.log();
    auto kept = read_file(token_file);
    ASSERT_TRUE(kept);
    token = kept->substr(0, 64);
    struct stat st {};
    ASSERT_EQ(::stat(token_file.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600u);
    EXPECT_NE(daemon.log().find("shown this once): " + token), std::string::npos) << daemon.log();
    EXPECT_EQ(call(port, "GET", "/api/status").status, 401);
    EXPECT_EQ(call(port, "GET", "/api/status", "", "Authorization: Bearer " + token + "x\r\n").status, 401);
    EXPECT_EQ(call(port, "GET", "/api/status", "", "Authorization: Bearer " + token + "\r\n").status, 200);
    EXPECT_EQ(daemon.stop(), 0);
  }
  DaemonProcess again(config, dir.path("stderr2.txt"));
  const int port = again.wait_for_port(kStartSeconds);
  ASSERT_GT(port, 0) << again.log();
  EXPECT_EQ(again.log().find(token), std::string::npos) << "printed a second time";
  EXPECT_NE(again.log().find("its token is in " + token_file), std::string::npos) << again.log();
  EXPECT_EQ(call(port, "GET", "/api/status", "", "Authorization: Bearer " + token + "\r\n").status, 200);
  EXPECT_EQ(again.stop(), 0);
}

// The page in a browser: headless Chromium loads what fabmarkd serves, a click on
// "giraffe" and the slider moved to 0.6 reach the frame path, and the page's own
// status line says so. The screenshot is kept as the test's artefact.
TEST(ControlPageOnFabmarkd, InABrowserGiraffeAndTheSliderReachTheNextProjectorFrame) {
  const std::string chromium = testing::find_chromium();
  if (chromium.empty())
    GTEST_SKIP() << "Chromium is not installed (toolchain/bootstrap installs Debian's chromium): the browser test "
                    "cannot run here";
  fabmark::testing::ScratchDir dir("fabmark_control_browser_");
  DaemonProcess daemon(write_config(dir, ""), dir.path("stderr.txt"));
  const int port = daemon.wait_for_port(kStartSeconds);
  ASSERT_GT(port, 0) << daemon.log();
  wait_for_tracking(port);
  const Reply before = call(port, "GET", "/api/thumbnails/projector.png");
  ASSERT_EQ(before.status, 200);

  testing::DevToolsPipe browser(chromium, dir.path("chromium-profile"));
  ASSERT_TRUE(browser.started());
  const std::string page = browser.open_page("http://127.0.0.1:" + std::to_string(port) + "/");
  ASSERT_FALSE(page.empty()) << "Chromium gave no page session";
  // Loaded, with its script run (the status line filled in) and both live views
  // shown (the buttons' place on the screen is final).
  std::string rate, views;
  for (int i = 0; i < 300 && (rate.find("fps") == std::string::npos || views != "true"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    rate = browser.evaluate(page, "document.getElementById('rate') ? document.getElementById('rate').textContent : ''");
    views = browser.evaluate(page,
                             "document.getElementById('projector-view').naturalWidth > 0 && "
                             "document.getElementById('ir-view').naturalWidth > 0");
  }
  ASSERT_NE(rate.find("fps"), std::string::npos) << "the page's status never came: '" << rate << "'";
  ASSERT_EQ(views, "true") << "the page's live views never came";
  const double frames_before = number_after(call(port, "GET", "/api/status").body, "frames");

  // A click where the "giraffe" button is on the screen.
  const std::string rect = browser.evaluate(
      page,
      "(() => { const r = document.querySelector('button[data-texture=\"giraffe\"]').getBoundingClientRect();"
      " return (r.left + r.width / 2) + ',' + (r.top + r.height / 2); })()");
  const auto comma = rect.find(',');
  ASSERT_NE(comma, std::string::npos) << rect;
  browser.click(page, std::atof(rect.c_str()), std::atof(rect.c_str() + comma + 1));
  // The slider dragged to 0.6 and let go (its change event, as a finger's release).
  browser.evaluate(page,
                   "(() => { const s = document.getElementById('specular'); s.value = '0.6';"
                   " s.dispatchEvent(new Event('change')); return s.value; })()");

  const std::string status = wait_for_shown(port, "", [](const std::string& s) {
    return s.find("\"texture\": \"giraffe\"") != std::string::npos &&
           s.find("\"specular\": 0.600") != std::string::npos;
  });
  const std::string shown = shown_of(status);
  ASSERT_NE(shown.find("\"texture\": \"giraffe\""), std::string::npos) << status;
  ASSERT_NE(shown.find("\"specular\": 0.600"), std::string::npos) << status;
  EXPECT_GE(number_after(shown, "since_frame"), frames_before) << shown;
  // The next projector frame after it: a thumbnail taken after the look was taken.
  const double since = number_after(shown, "since_frame");
  Reply after;
  bool newer = false;
  for (int i = 0; i < 300 && !newer; ++i) {
    after = call(port, "GET", "/api/thumbnails/projector.png");
    const auto at = after.head.find("X-Fabmark-Frame: ");
    newer = after.status == 200 && at != std::string::npos && std::atof(after.head.c_str() + at + 17) > since;
    if (!newer) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(newer) << "no projector thumbnail after frame " << since;
  auto a = image::decode_image(before.body, "before"), b = image::decode_image(after.body, "after");
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->size(), b->size());
  // The rainbow's hues against the giraffe's two browns, each through the same
  // compensation: most of the object's pixels change by more than a few levels
  // (the camera noise the loop adapts to is about one).
  int object = 0, changed = 0;
  for (int y = 0; y < a->rows; ++y)
    for (int x = 0; x < a->cols; ++x) {
      const cv::Vec3b p = a->at<cv::Vec3b>(y, x), q = b->at<cv::Vec3b>(y, x);
      if (p == cv::Vec3b(0, 0, 0) && q == cv::Vec3b(0, 0, 0)) continue;
      ++object;
      int most = 0;
      for (int c = 0; c < 3; ++c) most = std::max(most, std::abs(int(p[c]) - int(q[c])));
      changed += most > 8 ? 1 : 0;
    }
  EXPECT_GT(object, 500);
  EXPECT_GT(changed, object / 2) << changed << " of " << object;

  // The page's status line says it too (it polls twice a second).
  std::string line;
  for (int i = 0; i < 300 && line.rfind("giraffe, specular 0.60", 0) != 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    line = browser.evaluate(page, "document.getElementById('shown').textContent");
  }
  EXPECT_EQ(line.rfind("giraffe, specular 0.60", 0), 0u) << line;
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // the thumbnails refreshed
  const std::string png = browser.screenshot(page);
  ASSERT_GT(png.size(), 1000u);
  const std::string artefact = std::string(FABMARK_ARTEFACTS) + "/control_page.png";
  std::filesystem::create_directories(FABMARK_ARTEFACTS);
  ASSERT_TRUE(write_file_atomic(artefact, png));
  std::printf("the page's screenshot: %s\n", artefact.c_str());
  EXPECT_EQ(daemon.stop(), 0) << daemon.log();
}

}  // namespace
}  // namespace fabmark::control
