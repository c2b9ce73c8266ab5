// SPDX-License-Identifier: MIT
// The control page's HTTP API, apart from the socket: a request in, a reply out,
// so tests and the fuzzer drive it without a server (control_server.hpp puts it
// on one). Routes (the README documents them with curl):
//   GET  /                             the page; GET /control.js its script
//   GET  /api/status                   frame rate, pose, compensation error, the look shown
//   GET  /api/look, POST /api/look     the look: {"texture", "image", "specular", "compensation"}
//   GET  /api/textures                 the built-in textures and the pictures loaded
//   POST /api/textures                 a PNG or JPEG picture as the body: loaded, given a slot
//   GET  /api/thumbnails/projector.png, /api/thumbnails/ir.png
// With a token, every /api/ request must carry "Authorization: Bearer TOKEN"
// (401 otherwise); the page itself holds nothing secret and is served to anyone.
// No path names a file: uploads are written under generated names in the target's
// texture folder, and nothing is ever read from a path a request gives.
#pragma once

#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "app/control/control_target.hpp"

namespace fabmark::control {

struct HttpRequest {
  std::string_view method;  // "GET", "POST", ...
  std::string_view path;    // percent-decoded, without the query
  std::string_view authorization;
  std::string_view body;
};

struct HttpReply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

struct ControlApiOptions {
  std::string token;  // empty: no token asked (loopback only; the server enforces it)
  // An upload's limits: its bytes, and its pixels (the texture library's mip
  // pyramid takes at most 4096 a side).
  std::size_t max_upload_bytes = std::size_t{16} << 20;
  int max_upload_side = 4096;
};

class ControlApi {
 public:
  ControlApi(ControlTarget& target, ControlApiOptions options) : target_(target), options_(std::move(options)) {}

  // Any thread. Requests are served one at a time, but for uploads: those are
  // served one at a time beside the rest, so that decoding and loading a large
  // picture (hundreds of milliseconds) does not hold up the page's status polls.
  HttpReply handle(const HttpRequest& request);

  [[nodiscard]] const ControlApiOptions& options() const noexcept { return options_; }

 private:
  HttpReply route(const HttpRequest& request);
  HttpReply status_json();
  HttpReply look_json();
  HttpReply change_look(std::string_view body);
  HttpReply textures_json();
  HttpReply upload(std::string_view body);
  HttpReply thumbnail(bool projector);
  [[nodiscard]] std::string texture_name(const compensation::SurfaceTexture& t) const;

  ControlTarget& target_;
  ControlApiOptions options_;
  std::mutex serving_;    // every request but uploads
  std::mutex uploading_;  // uploads; uploads_ too
  unsigned uploads_ = 0;
};

// A JSON error reply: {"error": message}.
HttpReply error_reply(int status, std::string_view message);

// The page and its script (control_page.cpp).
std::string_view control_page_html() noexcept;
std::string_view control_page_script() noexcept;

}  // namespace fabmark::control
