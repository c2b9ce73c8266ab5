// SPDX-License-Identifier: MIT
// A ControlTarget that records what the API asked of it: the control page's tests
// and its fuzzer drive the API over it, without a loop.
#pragma once

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "app/control/control_target.hpp"
#include "app/image/image_io.hpp"

namespace fabmark::control::testing {

class FakeControlTarget final : public ControlTarget {
 public:
  LoopStatus loop;
  bool compensation = true;
  double error = 12.5;
  int slots = 8;
  std::string folder;
  compensation::SurfaceTexture texture;
  bool compensating = true;
  int choices = 0;
  std::vector<UploadedTexture> pictures;  // guarded by pictures_lock once requests run side by side
  bool have_thumbnail = true;
  // Called inside load_texture, before the picture is kept (a test holds an upload there).
  std::function<void()> while_loading;

  LoopStatus status() override { return loop; }
  [[nodiscard]] std::string rig_description() const override { return "fake rig"; }
  [[nodiscard]] const char* appearance() const override { return "covering"; }
  [[nodiscard]] bool has_compensation() const override { return compensation; }
  [[nodiscard]] double compensation_error() const override { return error; }
  bool shown(pipeline::ShownLook& out) const override {
    out = {texture, compensating, 7, static_cast<std::uint64_t>(choices)};
    return true;
  }
  Status choose(const compensation::SurfaceTexture& t, bool on) override {
    texture = t;
    compensating = on;
    ++choices;
    return Status::ok();
  }
  [[nodiscard]] compensation::SurfaceTexture chosen_texture() const override { return texture; }
  [[nodiscard]] bool chosen_compensating() const override { return compensating; }
  [[nodiscard]] std::vector<UploadedTexture> textures() const override {
    const std::lock_guard<std::mutex> lock(pictures_lock);
    return pictures;
  }
  [[nodiscard]] int texture_slots() const override { return slots; }
  Result<int> load_texture(const std::string& path) override {
    // As the library does: the file must decode.
    auto image = image::read_image(path);
    if (!image) return image.status();
    if (while_loading) while_loading();
    const auto slash = path.rfind('/');
    const std::lock_guard<std::mutex> lock(pictures_lock);
    pictures.push_back({static_cast<int>(pictures.size()), path.substr(slash + 1)});
    return pictures.back().slot;
  }
  [[nodiscard]] std::string texture_folder() const override { return folder; }
  bool ir_thumbnail(pipeline::Thumbnail& out) override { return fill(out, 1); }
  bool projector_thumbnail(pipeline::Thumbnail& out) override { return fill(out, 3); }

 private:
  mutable std::mutex pictures_lock;
  bool fill(pipeline::Thumbnail& out, int channels) const {
    if (!have_thumbnail) return false;
    out.width = 4;
    out.height = 2;
    out.channels = channels;
    out.frame = 99;
    for (int i = 0; i < 8 * channels; ++i) out.pixels[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(30 * i);
    return true;
  }
};

}  // namespace fabmark::control::testing
