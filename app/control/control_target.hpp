// SPDX-License-Identifier: MIT
// What the control page can see and change of a running appliance: an interface so
// the API is tested (and fuzzed) over a fake, and served over the real loop
// (appliance_control.hpp). Every call comes from the HTTP server's threads, never
// from the frame path, one at a time (the API takes a lock) but for an upload's:
// load_texture and what an upload reads (has_compensation, textures,
// texture_slots, texture_folder) may run beside one other request's calls, so
// textures() must be safe beside load_texture() (the texture library's readers
// are lock-free).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "app/compensation/surface_texture.hpp"
#include "app/pipeline/compensation_stage.hpp"
#include "app/pipeline/live_view.hpp"
#include "platform/status.hpp"

namespace fabmark::control {

struct LoopStatus {
  std::uint64_t frames = 0;    // presented so far
  double frame_rate_hz = 0;    // over the last second or so
  bool pose_found = false;     // a pose from IR frames exposed within the last second
  const char* state = "none";  // "tracking", "held", "lost", "none" (never a pose)
  int markers = 0;             // the markers that pose rests on
  double pose_age_s = -1;      // since its IR exposure; < 0 without one
  bool ir_pairs_flow = true;   // IR pairs arrived within the last second
};

struct UploadedTexture {
  int slot = -1;
  std::string name;  // the file's name in the texture folder
};

class ControlTarget {
 public:
  virtual ~ControlTarget() = default;

  [[nodiscard]] virtual LoopStatus status() = 0;
  [[nodiscard]] virtual std::string rig_description() const = 0;
  [[nodiscard]] virtual const char* appearance() const = 0;  // the printed markers' (fixed by the print)

  // Without the compensation stage there is no texture to choose.
  [[nodiscard]] virtual bool has_compensation() const = 0;
  // Mean |capture - target| over the object in the last RGB frame (0-255); < 0: none yet.
  [[nodiscard]] virtual double compensation_error() const = 0;
  // What the frame path shows now; false before its first frame.
  virtual bool shown(pipeline::ShownLook& out) const = 0;
  // The look to show from the next frame; a refusal keeps the last one.
  virtual Status choose(const compensation::SurfaceTexture& texture, bool compensating) = 0;
  // The last look chosen (the configured one at first).
  [[nodiscard]] virtual compensation::SurfaceTexture chosen_texture() const = 0;
  [[nodiscard]] virtual bool chosen_compensating() const = 0;

  // The image textures loaded so far, and a new one from a file already checked.
  [[nodiscard]] virtual std::vector<UploadedTexture> textures() const = 0;
  [[nodiscard]] virtual int texture_slots() const = 0;
  virtual Result<int> load_texture(const std::string& path) = 0;
  // Where uploads are written (created if missing).
  [[nodiscard]] virtual std::string texture_folder() const = 0;

  virtual bool ir_thumbnail(pipeline::Thumbnail& out) = 0;
  virtual bool projector_thumbnail(pipeline::Thumbnail& out) = 0;
};

}  // namespace fabmark::control
