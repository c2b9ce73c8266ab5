// SPDX-License-Identifier: MIT
#include "app/control/control_api.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <opencv2/imgproc.hpp>

#include "app/cli/json_text.hpp"
#include "app/control/control_token.hpp"
#include "app/control/json_object.hpp"
#include "app/control/upload_decoder.hpp"
#include "app/image/image_io.hpp"
#include "platform/atomic_file.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::control {

namespace {

using cli::json_number;
using cli::json_quote;

const char* yes(bool b) noexcept { return b ? "true" : "false"; }

HttpReply json_reply(int status, std::string body) {
  HttpReply r;
  r.status = status;
  r.body = std::move(body);
  return r;
}

HttpReply method_not_allowed(const char* allow) {
  HttpReply r = error_reply(405, std::string("this path takes ") + allow);
  r.headers.emplace_back("Allow", allow);
  return r;
}

// 2xx and 4xx replies from a Status: what a refusal means for the client.
int http_status_of(const Status& s) noexcept {
  switch (s.code()) {
    case ErrorCode::out_of_range: return 413;
    case ErrorCode::unsupported:
    case ErrorCode::parse_error: return 415;
    default: return 400;
  }
}

Status mkdir_if_missing(const std::string& dir) {
  if (::mkdir(dir.c_str(), 0755) == 0 || errno == EEXIST) {
    struct stat st {};
    if (::stat(dir.c_str(), &st) != 0) return errno_status("stat", dir);
    if (!S_ISDIR(st.st_mode))
      return Status::error(ErrorCode::invalid_argument, "%s: the texture folder is not a folder", dir.c_str());
    return Status::ok();
  }
  return errno_status("mkdir (the texture folder)", dir);
}

std::string base_name(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

HttpReply error_reply(int status, std::string_view message) {
  return json_reply(status, "{\"error\": " + json_quote(message) + "}\n");
}

HttpReply ControlApi::handle(const HttpRequest& request) {
  const bool uploading = request.path == "/api/textures" && request.method == "POST";
  const std::lock_guard<std::mutex> lock(uploading ? uploading_ : serving_);
  return route(request);
}

HttpReply ControlApi::route(const HttpRequest& request) {
  const std::string_view path = request.path;
  const bool get = request.method == "GET" || request.method == "HEAD";
  const bool post = request.method == "POST";
  if (path == "/" || path == "/index.html") {
    if (!get) return method_not_allowed("GET");
    HttpReply r;
    r.content_type = "text/html; charset=utf-8";
    r.body = control_page_html();
    return r;
  }
  if (path == "/control.js") {
    if (!get) return method_not_allowed("GET");
    HttpReply r;
    r.content_type = "text/javascript; charset=utf-8";
    r.body = control_page_script();
    return r;
  }
  if (path.substr(0, 5) != "/api/") return error_reply(404, "no such page (the API is under /api/)");
  if (!options_.token.empty() && !tokens_equal(bearer_token(request.authorization), options_.token)) {
    HttpReply r = error_reply(401, request.authorization.empty()
                                       ? "this API needs the token: send \"Authorization: Bearer TOKEN\""
                                       : "wrong token");
    r.headers.emplace_back("WWW-Authenticate", "Bearer");
    return r;
  }
  if (path == "/api/status") return get ? status_json() : method_not_allowed("GET");
  if (path == "/api/look") {
    if (get) return look_json();
    if (post) return change_look(request.body);
    return method_not_allowed("GET, POST");
  }
  if (path == "/api/textures") {
    if (get) return textures_json();
    if (post) return upload(request.body);
    return method_not_allowed("GET, POST");
  }
  if (path == "/api/thumbnails/projector.png") return get ? thumbnail(true) : method_not_allowed("GET");
  if (path == "/api/thumbnails/ir.png") return get ? thumbnail(false) : method_not_allowed("GET");
  return error_reply(404, "no such API call (see the README: status, look, textures, thumbnails)");
}

std::string ControlApi::texture_name(const compensation::SurfaceTexture& t) const {
  if (t.image < 0) return compensation::to_string(t.pattern);
  for (const UploadedTexture& u : target_.textures())
    if (u.slot == t.image) return u.name;
  return "picture " + std::to_string(t.image);
}

HttpReply ControlApi::status_json() {
  const LoopStatus s = target_.status();
  std::string j = "{\n";
  j += "  \"frames\": " + std::to_string(s.frames) + ",\n";
  j += "  \"frame_rate_hz\": " + json_number(s.frame_rate_hz, "%.1f") + ",\n";
  j += "  \"ir_pairs_flow\": " + std::string(yes(s.ir_pairs_flow)) + ",\n";
  j += "  \"pose\": {\"found\": " + std::string(yes(s.pose_found)) + ", \"state\": " + json_quote(s.state) +
       ", \"markers\": " + std::to_string(s.markers) +
       ", \"age_s\": " + (s.pose_age_s < 0 ? std::string("null") : json_number(s.pose_age_s, "%.3f")) + "},\n";
  const double e = target_.compensation_error();
  j += "  \"compensation\": {\"available\": " + std::string(yes(target_.has_compensation())) +
       ", \"on\": " + yes(target_.chosen_compensating()) +
       ", \"error\": " + (e < 0 ? std::string("null") : json_number(e, "%.2f")) + "},\n";
  pipeline::ShownLook shown;
  if (target_.shown(shown)) {
    j += "  \"shown\": {\"texture\": " + json_quote(texture_name(shown.texture)) +
         ", \"image\": " + std::to_string(shown.texture.image) +
         ", \"specular\": " + json_number(shown.texture.specular, "%.3f") +
         ", \"compensating\": " + yes(shown.compensating) + ", \"since_frame\": " + std::to_string(shown.since_frame) +
         ", \"request\": " + std::to_string(shown.texture_request) + "},\n";
  } else {
    j += "  \"shown\": null,\n";
  }
  j += "  \"appearance\": " + json_quote(target_.appearance()) + ",\n";
  j += "  \"rig\": " + json_quote(target_.rig_description()) + "\n}\n";
  return json_reply(200, std::move(j));
}

HttpReply ControlApi::look_json() {
  const compensation::SurfaceTexture t = target_.chosen_texture();
  return json_reply(200, "{\"texture\": " + json_quote(texture_name(t)) + ", \"image\": " + std::to_string(t.image) +
                             ", \"specular\": " + json_number(t.specular, "%.3f") +
                             ", \"compensation\": " + yes(target_.chosen_compensating()) + "}\n");
}

HttpReply ControlApi::change_look(std::string_view body) {
  auto object = JsonObject::parse(body);
  if (!object)
    return error_reply(object.status().code() == ErrorCode::out_of_range ? 413 : 400, object.status().c_str());
  if (object->members().empty())
    return error_reply(400, "nothing to change: give texture, image, specular or compensation");
  if (!target_.has_compensation())
    return error_reply(409,
                       "fabmarkd runs without the compensation stage (compensation: false in its config): there is no "
                       "texture to choose");
  compensation::SurfaceTexture t = target_.chosen_texture();
  bool compensating = target_.chosen_compensating();
  bool texture_given = false;
  for (const JsonMember& m : object->members()) {
    const auto wrong_type = [&](const char* wanted) {
      return error_reply(400, "\"" + m.key + "\" must be " + wanted + ", not " + json_type_name(m));
    };
    if (m.key == "texture") {
      const auto* name = std::get_if<std::string>(&m.value);
      if (name == nullptr) return wrong_type("a string");
      if (texture_given) return error_reply(400, "give \"texture\" or \"image\", not both");
      texture_given = true;
      if (auto p = compensation::parse_pattern(*name)) {
        t.pattern = *p;
        t.image = -1;
        continue;
      }
      int slot = -1;
      for (const UploadedTexture& u : target_.textures())
        if (u.name == *name) slot = u.slot;
      if (slot < 0)
        return error_reply(400, "\"texture\": '" + *name + "' is none of " + compensation::pattern_names() +
                                    " nor a picture loaded (GET /api/textures)");
      t.image = static_cast<std::int8_t>(slot);
    } else if (m.key == "image") {
      const auto* v = std::get_if<double>(&m.value);
      if (v == nullptr) return wrong_type("a number");
      if (texture_given) return error_reply(400, "give \"texture\" or \"image\", not both");
      texture_given = true;
      const int slots = target_.texture_slots();
      if (*v != std::floor(*v) || *v < 0 || *v >= slots)
        return error_reply(400, "\"image\": a slot from 0 to " + std::to_string(slots - 1) + " (GET /api/textures)");
      t.image = static_cast<std::int8_t>(*v);
    } else if (m.key == "specular") {
      const auto* v = std::get_if<double>(&m.value);
      if (v == nullptr) return wrong_type("a number");
      if (*v < 0 || *v > 1) return error_reply(400, "\"specular\" must be between 0 (matte) and 1");
      t.specular = static_cast<float>(*v);
    } else if (m.key == "compensation") {
      const auto* v = std::get_if<bool>(&m.value);
      if (v == nullptr) return wrong_type("true or false");
      compensating = *v;
    } else {
      return error_reply(400,
                         "unknown key \"" + m.key + "\"; the look's keys are texture, image, specular, compensation");
    }
  }
  if (Status s = target_.choose(t, compensating); !s) return error_reply(409, s.c_str());
  return look_json();
}

HttpReply ControlApi::textures_json() {
  std::string j = "{\"builtin\": [";
  const char* names[] = {"brick", "giraffe", "cheetah", "checker", "uniform", "rainbow"};
  for (std::size_t i = 0; i < std::size(names); ++i) j += std::string(i ? ", " : "") + json_quote(names[i]);
  j += "], \"pictures\": [";
  const auto loaded = target_.textures();
  for (std::size_t i = 0; i < loaded.size(); ++i)
    j += std::string(i ? ", " : "") + "{\"slot\": " + std::to_string(loaded[i].slot) +
         ", \"name\": " + json_quote(loaded[i].name) + "}";
  j += "], \"slots\": " + std::to_string(target_.texture_slots());
  char limits[160];
  std::snprintf(limits, sizeof limits, ", \"upload_max_bytes\": %zu, \"upload_max_side\": %d}\n",
                options_.max_upload_bytes, options_.max_upload_side);
  j += limits;
  return json_reply(200, std::move(j));
}

HttpReply ControlApi::upload(std::string_view body) {
  if (!target_.has_compensation())
    return error_reply(409, "fabmarkd runs without the compensation stage (compensation: false): no picture is shown");
  if (static_cast<int>(target_.textures().size()) >= target_.texture_slots())
    return error_reply(507, "the texture library is full (" + std::to_string(target_.texture_slots()) +
                                " pictures, the most one run keeps); restart fabmarkd to choose others");
  auto decoded = decode_upload(body, {options_.max_upload_bytes, options_.max_upload_side});
  if (!decoded) return error_reply(http_status_of(decoded.status()), decoded.status().c_str());
  const std::string folder = target_.texture_folder();
  if (Status s = mkdir_if_missing(folder); !s) return error_reply(500, s.c_str());
  // A generated name: nothing of the request reaches the file system.
  std::string path;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    char name[96];
    std::snprintf(name, sizeof name, "upload-%lld-%u.%s", static_cast<long long>(std::time(nullptr)), ++uploads_,
                  decoded->extension);
    const std::string candidate = folder + "/" + name;
    struct stat st {};
    if (::lstat(candidate.c_str(), &st) != 0 && errno == ENOENT) {
      path = candidate;
      break;
    }
  }
  if (path.empty()) return error_reply(500, "no free name for the upload in " + folder);
  if (Status s = write_file_atomic(path, body); !s) return error_reply(500, s.c_str());
  auto slot = target_.load_texture(path);
  if (!slot) {
    ::unlink(path.c_str());  // nothing kept that the library refused
    return error_reply(slot.status().code() == ErrorCode::out_of_range ? 507 : 415, slot.status().c_str());
  }
  return json_reply(201, "{\"slot\": " + std::to_string(*slot) + ", \"name\": " + json_quote(base_name(path)) +
                             ", \"width\": " + std::to_string(decoded->image.cols) +
                             ", \"height\": " + std::to_string(decoded->image.rows) + "}\n");
}

HttpReply ControlApi::thumbnail(bool projector) {
  // On the heap: 196 KiB is more than a server thread's stack should hold.
  auto t = std::make_unique<pipeline::Thumbnail>();
  if (!(projector ? target_.projector_thumbnail(*t) : target_.ir_thumbnail(*t)))
    return error_reply(503, projector ? "no projector frame yet" : "no IR frame yet");
  cv::Mat image(t->height, t->width, t->channels == 1 ? CV_8UC1 : CV_8UC3, t->pixels.data());
  cv::Mat file_order;
  if (t->channels == 3)
    cv::cvtColor(image, file_order, cv::COLOR_RGB2BGR);  // encode_image takes OpenCV's order
  else
    file_order = image;
  auto png = image::encode_image(file_order, "png");
  if (!png) return error_reply(500, png.status().c_str());
  HttpReply r;
  r.content_type = "image/png";
  r.body = std::move(*png);
  r.headers.emplace_back("X-Fabmark-Frame", std::to_string(t->frame));
  return r;
}

}  // namespace fabmark::control
