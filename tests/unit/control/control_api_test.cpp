// SPDX-License-Identifier: MIT
// The control page's API over a real socket on loopback: the server of fabmarkd
// (ControlServer, cpp-httplib) in front of a fake target, spoken to with raw
// HTTP/1.1 bytes so that nothing between the test and the server rewrites a path.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <dirent.h>
#include <chrono>
#include <cstdlib>
#include <future>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "app/control/control_api.hpp"
#include "app/control/control_server.hpp"
#include "app/image/image_io.hpp"
#include "platform/atomic_file.hpp"
#include "tests/unit/control/fake_control_target.hpp"
#include "tests/unit/control/raw_http.hpp"

namespace fabmark::control {
namespace {

using testing::call;
using testing::raw;
using testing::Reply;

std::string fresh_dir() {
  std::string d = ::testing::TempDir() + "control_api_XXXXXX";
  return mkdtemp(d.data());
}

std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> out;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d))
      if (e->d_name[0] != '.') out.emplace_back(e->d_name);
    ::closedir(d);
  }
  return out;
}

std::string png_of(int w, int h) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(40, 120, 200));
  auto png = image::encode_image(m, "png");
  return png ? *png : std::string();
}

class ControlApiOverSocket : public ::testing::Test {
 protected:
  void start(ControlApiOptions options = {}, ControlServerOptions server = {}) {
    target_.folder = fresh_dir() + "/textures";
    api_ = std::make_unique<ControlApi>(target_, std::move(options));
    server.port = 0;
    auto s = ControlServer::start(*api_, server);
    ASSERT_TRUE(s) << s.status().c_str();
    server_ = std::move(*s);
    port_ = server_->port();
  }
  testing::FakeControlTarget target_;
  std::unique_ptr<ControlApi> api_;
  std::unique_ptr<ControlServer> server_;
  int port_ = 0;
};

TEST_F(ControlApiOverSocket, ThePageAndItsScriptAreServedWithTheirSecurityHeaders) {
  start();
  const Reply page = call(port_, "GET", "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_TRUE(page.has_header("Content-Type: text/html")) << page.head;
  EXPECT_TRUE(page.has_header("Content-Security-Policy: default-src 'self'")) << page.head;
  EXPECT_TRUE(page.has_header("X-Content-Type-Options: nosniff"));
  EXPECT_NE(page.body.find("data-texture=\"giraffe\""), std::string::npos);
  EXPECT_NE(page.body.find("id=\"specular\""), std::string::npos);
  const Reply script = call(port_, "GET", "/control.js");
  EXPECT_EQ(script.status, 200);
  EXPECT_TRUE(script.has_header("Content-Type: text/javascript"));
  EXPECT_NE(script.body.find("'Bearer '"), std::string::npos);
}

TEST_F(ControlApiOverSocket, StatusSaysWhatTheLoopDoes) {
  start();
  target_.loop.frames = 1234;
  target_.loop.frame_rate_hz = 59.94;
  target_.loop.pose_found = true;
  target_.loop.state = "tracking";
  target_.loop.markers = 11;
  target_.loop.pose_age_s = 0.021;
  const Reply r = call(port_, "GET", "/api/status");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_TRUE(r.has_header("Content-Type: application/json"));
  EXPECT_NE(r.body.find("\"frames\": 1234,"), std::string::npos) << r.body;
  EXPECT_NE(r.body.find("\"frame_rate_hz\": 59.9,"), std::string::npos) << r.body;
  EXPECT_NE(r.body.find(R"("pose": {"found": true, "state": "tracking", "markers": 11, "age_s": 0.021})"),
            std::string::npos)
      << r.body;
  EXPECT_NE(r.body.find(R"("compensation": {"available": true, "on": true, "error": 12.50})"), std::string::npos);
  EXPECT_NE(r.body.find(R"("appearance": "covering")"), std::string::npos);
}

TEST_F(ControlApiOverSocket, TheLookChangesByPartsAndBadBodiesAreRefusedWithTheReason) {
  start();
  Reply r = call(port_, "POST", "/api/look", R"({"texture": "giraffe", "specular": 0.4})");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(target_.texture.pattern, compensation::Pattern::giraffe);
  EXPECT_FLOAT_EQ(target_.texture.specular, 0.4f);
  EXPECT_EQ(r.body, "{\"texture\": \"giraffe\", \"image\": -1, \"specular\": 0.400, \"compensation\": true}\n");
  r = call(port_, "POST", "/api/look", R"({"compensation": false})");
  ASSERT_EQ(r.status, 200);
  EXPECT_FALSE(target_.compensating);
  EXPECT_EQ(target_.texture.pattern, compensation::Pattern::giraffe);  // the rest kept
  EXPECT_EQ(target_.choices, 2);

  struct Bad {
    const char* body;
    const char* message;
  };
  const Bad bad[] = {
      {"{\"texture\": ", "the text ends where a value was expected"},
      {"not json", "a JSON object ('{') expected at byte 0"},
      {R"({"texture": "teapot"})", "'teapot' is none of rainbow, brick, giraffe"},
      {R"({"texture": 3})", "\"texture\" must be a string, not a number"},
      {R"({"specular": 1.5})", "\"specular\" must be between 0 (matte) and 1"},
      {R"({"specular": "high"})", "\"specular\" must be a number, not a string"},
      {R"({"compensation": "no"})", "\"compensation\" must be true or false, not a string"},
      {R"({"image": 9})", "\"image\": a slot from 0 to 7"},
      {R"({"texture": "brick", "image": 0})", "give \"texture\" or \"image\", not both"},
      {R"({"shininess": 3})", "unknown key \"shininess\"; the look's keys are texture, image, specular, compensation"},
      {"{}", "nothing to change"},
  };
  for (const Bad& b : bad) {
    r = call(port_, "POST", "/api/look", b.body);
    EXPECT_EQ(r.status, 400) << b.body;
    EXPECT_NE(testing::error_message(r.body).find(b.message), std::string::npos) << b.body << " -> " << r.body;
  }
  EXPECT_EQ(target_.choices, 2);  // nothing refused reached the loop
  target_.compensation = false;
  r = call(port_, "POST", "/api/look", R"({"texture": "brick"})");
  EXPECT_EQ(r.status, 409);
  EXPECT_NE(r.body.find("compensation: false"), std::string::npos);
}

TEST_F(ControlApiOverSocket, APictureIsUploadedUnderAGeneratedNameAndChosenByIt) {
  start();
  const std::string png = png_of(64, 32);
  Reply r = call(port_, "POST", "/api/textures", png, "", "image/png");
  ASSERT_EQ(r.status, 201) << r.body;
  const auto files = files_in(target_.folder);
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].rfind("upload-", 0), 0u);
  EXPECT_NE(r.body.find("\"name\": \"" + files[0] + "\""), std::string::npos) << r.body;
  EXPECT_NE(r.body.find("\"width\": 64, \"height\": 32"), std::string::npos);
  // The bytes kept are the bytes sent.
  auto kept = read_file(target_.folder + "/" + files[0]);
  ASSERT_TRUE(kept);
  EXPECT_EQ(*kept, png);
  r = call(port_, "POST", "/api/look", "{\"texture\": \"" + files[0] + "\"}");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(target_.texture.image, 0);
  r = call(port_, "GET", "/api/textures");
  EXPECT_NE(r.body.find("\"pictures\": [{\"slot\": 0, \"name\": \"" + files[0] + "\"}]"), std::string::npos) << r.body;
}

TEST_F(ControlApiOverSocket, StatusAndLookAreAnsweredWhileAnUploadIsBeingLoaded) {
  // The upload is held inside load_texture (where the library decodes the picture
  // and builds its pyramid) until the status poll and a look change have been
  // answered: served one at a time with the upload they could never be. A wait
  // that ends is not timed; a minute only ends the test instead of hanging CI.
  start();
  std::promise<void> entered, release;
  std::shared_future<void> released = release.get_future().share();
  target_.while_loading = [&entered, released] {
    entered.set_value();
    released.wait();
  };
  auto upload = std::async(std::launch::async,
                           [&] { return call(port_, "POST", "/api/textures", png_of(64, 32), "", "image/png"); });
  ASSERT_EQ(entered.get_future().wait_for(std::chrono::minutes(1)), std::future_status::ready);
  auto others = std::async(std::launch::async, [&] {
    const Reply status = call(port_, "GET", "/api/status");
    const Reply look = call(port_, "POST", "/api/look", "{\"specular\": 0.5}");
    return std::make_pair(status, look);
  });
  const bool answered = others.wait_for(std::chrono::minutes(1)) == std::future_status::ready;
  release.set_value();
  ASSERT_TRUE(answered) << "the status poll waited behind the upload";
  const auto [status, look] = others.get();
  EXPECT_EQ(status.status, 200) << status.body;
  EXPECT_EQ(look.status, 200) << look.body;
  EXPECT_FLOAT_EQ(target_.texture.specular, 0.5f);
  const Reply uploaded = upload.get();
  EXPECT_EQ(uploaded.status, 201) << uploaded.body;
  EXPECT_EQ(target_.textures().size(), 1u);
}

TEST_F(ControlApiOverSocket, OversizedCorruptAndNonImageUploadsAreRefusedAndNothingIsKept) {
  ControlApiOptions o;
  o.max_upload_bytes = 64 * 1024;
  o.max_upload_side = 100;
  start(o);
  // More bytes than allowed: the parser refuses the body unread.
  Reply r = call(port_, "POST", "/api/textures", std::string(64 * 1024 + 10, 'x'), "", "image/png");
  EXPECT_EQ(r.status, 413);
  EXPECT_NE(r.body.find("larger than the control page takes"), std::string::npos) << r.body;
  // More pixels than allowed, in a small file: refused by its header, before decoding.
  r = call(port_, "POST", "/api/textures", png_of(101, 2), "", "image/png");
  EXPECT_EQ(r.status, 413);
  EXPECT_NE(r.body.find("the picture is 101x2 pixels; at most 100x100 are taken"), std::string::npos) << r.body;
  // A PNG cut short: its header is fine, its pixels are not there.
  const std::string png = png_of(50, 50);
  r = call(port_, "POST", "/api/textures", png.substr(0, 60), "", "image/png");
  EXPECT_EQ(r.status, 415);
  EXPECT_NE(r.body.find("the upload"), std::string::npos) << r.body;
  r = call(port_, "POST", "/api/textures", "GIF89a not a picture we take", "", "image/gif");
  EXPECT_EQ(r.status, 415);
  EXPECT_NE(r.body.find("not a PNG or JPEG image"), std::string::npos) << r.body;
  EXPECT_TRUE(files_in(target_.folder).empty());
  EXPECT_TRUE(target_.pictures.empty());
  // A full library says so.
  target_.slots = 0;
  r = call(port_, "POST", "/api/textures", png_of(8, 8), "", "image/png");
  EXPECT_EQ(r.status, 507);
  EXPECT_NE(r.body.find("the texture library is full"), std::string::npos);
}

TEST_F(ControlApiOverSocket, NoRequestPathReachesTheFileSystem) {
  start();
  // Traversals as a browser, curl or an attacker may spell them; httplib decodes
  // the percent forms before routing, and no route maps a path to a file.
  const char* paths[] = {"/../../../../etc/passwd",
                         "/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
                         "/%2E%2E%2F%2E%2E%2Fetc%2Fpasswd",
                         "/api/../../etc/passwd",
                         "/api/textures/../../../../etc/passwd",
                         "/api/textures/%2e%2e%2f%2e%2e%2fetc%2fpasswd",
                         "/api/thumbnails/..%2f..%2f..%2fetc%2fpasswd",
                         "//etc/passwd",
                         "/api/textures/upload-1-1.png",
                         "/control.js/../../etc/passwd",
                         "/..%c0%af..%c0%afetc/passwd"};
  for (const char* p : paths) {
    const Reply r = call(port_, "GET", p);
    EXPECT_TRUE(r.status == 404 || r.status == 400) << p << " -> " << r.status;
    EXPECT_EQ(r.body.find("root:"), std::string::npos) << p;
  }
}

TEST_F(ControlApiOverSocket, WrongMethodsAnd404sAreJson) {
  start();
  Reply r = call(port_, "DELETE", "/api/status");
  EXPECT_EQ(r.status, 405);
  EXPECT_TRUE(r.has_header("Allow: GET"));
  r = call(port_, "PUT", "/api/look", "{}");
  EXPECT_EQ(r.status, 405);
  EXPECT_TRUE(r.has_header("Allow: GET, POST"));
  r = call(port_, "GET", "/api/nothing");
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.body.rfind("{\"error\": ", 0), 0u) << r.body;
  r = raw(port_, "THIS IS NOT HTTP\r\n\r\n");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.body.find("could not be read as HTTP"), std::string::npos) << r.body;
}

TEST_F(ControlApiOverSocket, ThumbnailsArePngsOfTheLoopsPictures) {
  start();
  Reply r = call(port_, "GET", "/api/thumbnails/projector.png");
  ASSERT_EQ(r.status, 200);
  EXPECT_TRUE(r.has_header("Content-Type: image/png"));
  EXPECT_TRUE(r.has_header("X-Fabmark-Frame: 99"));
  auto decoded = image::decode_image(r.body, "thumbnail");
  ASSERT_TRUE(decoded) << decoded.status().c_str();
  ASSERT_EQ(decoded->cols, 4);
  ASSERT_EQ(decoded->rows, 2);
  // The fake's pixel k holds 30 k (R, G, B in order); the PNG decodes to B, G, R.
  EXPECT_EQ(decoded->at<cv::Vec3b>(0, 1), cv::Vec3b(150, 120, 90));
  r = call(port_, "GET", "/api/thumbnails/ir.png");
  ASSERT_EQ(r.status, 200);
  decoded = image::decode_image(r.body, "thumbnail");
  ASSERT_TRUE(decoded);
  EXPECT_EQ(decoded->channels(), 1);
  EXPECT_EQ(decoded->at<std::uint8_t>(1, 3), 210);
  target_.have_thumbnail = false;
  EXPECT_EQ(call(port_, "GET", "/api/thumbnails/ir.png").status, 503);
}

TEST_F(ControlApiOverSocket, WithATokenTheApiAnswersOnlyToItAndThePageStaysOpen) {
  ControlApiOptions o;
  o.token = "0123456789abcdef0123456789abcdef";
  start(o);
  Reply r = call(port_, "GET", "/api/status");
  EXPECT_EQ(r.status, 401);
  EXPECT_TRUE(r.has_header("WWW-Authenticate: Bearer"));
  EXPECT_EQ(testing::error_message(r.body), "this API needs the token: send \"Authorization: Bearer TOKEN\"") << r.body;
  r = call(port_, "GET", "/api/status", "", "Authorization: Bearer 0123456789abcdef0123456789abcdee\r\n");
  EXPECT_EQ(r.status, 401);
  EXPECT_NE(r.body.find("wrong token"), std::string::npos);
  r = call(port_, "POST", "/api/look", R"({"texture": "brick"})", "Authorization: Bearer wrong\r\n");
  EXPECT_EQ(r.status, 401);
  EXPECT_EQ(target_.choices, 0);
  r = call(port_, "GET", "/api/status", "", "Authorization: Bearer 0123456789abcdef0123456789abcdef\r\n");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(call(port_, "GET", "/").status, 200);
}

TEST(ControlServer, BeyondLoopbackItNeedsATokenAndABadAddressIsRefused) {
  testing::FakeControlTarget target;
  ControlApi open(target, {});
  ControlServerOptions o;
  o.address = "0.0.0.0";
  o.port = 0;
  auto refused = ControlServer::start(open, o);
  ASSERT_FALSE(refused);
  EXPECT_NE(std::string(refused.status().c_str()).find("needs a token"), std::string::npos);
  o.address = "not-an-address";
  ControlApiOptions with_token;
  with_token.token = "0123456789abcdef0123456789abcdef";
  ControlApi closed(target, with_token);
  auto bad = ControlServer::start(closed, o);
  ASSERT_FALSE(bad);
  EXPECT_NE(std::string(bad.status().c_str()).find("cannot listen on not-an-address"), std::string::npos)
      << bad.status().c_str();
  EXPECT_TRUE(is_loopback("127.0.0.1"));
  EXPECT_TRUE(is_loopback("127.3.2.1"));
  EXPECT_TRUE(is_loopback("::1"));
  EXPECT_FALSE(is_loopback("0.0.0.0"));
  EXPECT_FALSE(is_loopback("192.168.1.20"));
}

TEST(ControlServer, APortInUseIsNamed) {
  testing::FakeControlTarget target;
  ControlApi api(target, {});
  ControlServerOptions o;
  o.port = 0;
  auto first = ControlServer::start(api, o);
  ASSERT_TRUE(first);
  o.port = (*first)->port();
  auto second = ControlServer::start(api, o);
  ASSERT_FALSE(second);
  EXPECT_NE(std::string(second.status().c_str()).find("port " + std::to_string(o.port)), std::string::npos)
      << second.status().c_str();
}

}  // namespace
}  // namespace fabmark::control
