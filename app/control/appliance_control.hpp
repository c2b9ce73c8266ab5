// SPDX-License-Identifier: MIT
// The control page's view of the running loop: a ControlTarget over the
// Appliance (progress, poses), the compensation stage (the look, by its
// mailboxes), the texture library and the live thumbnails.
#pragma once

#include <memory>
#include <string>

#include "app/compensation/texture_library.hpp"
#include "app/control/control_target.hpp"
#include "app/pipeline/appliance.hpp"

namespace fabmark::control {

struct ApplianceControlParts {
  pipeline::Appliance* appliance = nullptr;
  pipeline::CompensationStage* stage = nullptr;  // null: the loop runs without compensation
  std::shared_ptr<compensation::TextureLibrary> textures;
  pipeline::LiveView* live = nullptr;
  compensation::SurfaceTexture texture;  // the configured look
  const char* appearance = "naive";
  std::string rig;
  std::string texture_folder;
};

class ApplianceControl final : public ControlTarget {
 public:
  explicit ApplianceControl(ApplianceControlParts parts);

  LoopStatus status() override;
  [[nodiscard]] std::string rig_description() const override { return parts_.rig; }
  [[nodiscard]] const char* appearance() const override { return parts_.appearance; }
  [[nodiscard]] bool has_compensation() const override { return parts_.stage != nullptr; }
  [[nodiscard]] double compensation_error() const override;
  bool shown(pipeline::ShownLook& out) const override;
  Status choose(const compensation::SurfaceTexture& texture, bool compensating) override;
  [[nodiscard]] compensation::SurfaceTexture chosen_texture() const override { return chosen_; }
  [[nodiscard]] bool chosen_compensating() const override { return compensating_; }
  [[nodiscard]] std::vector<UploadedTexture> textures() const override;
  [[nodiscard]] int texture_slots() const override { return compensation::TextureLibrary::kSlots; }
  Result<int> load_texture(const std::string& path) override;
  [[nodiscard]] std::string texture_folder() const override { return parts_.texture_folder; }
  bool ir_thumbnail(pipeline::Thumbnail& out) override;
  bool projector_thumbnail(pipeline::Thumbnail& out) override;

 private:
  ApplianceControlParts parts_;
  compensation::SurfaceTexture chosen_;
  bool compensating_ = true;
  // The frame rate and IR flow over the interval between two samples a second or
  // more apart (the page asks several times a second).
  MonoNs sample_ns_ = 0;
  std::uint64_t sample_frames_ = 0, sample_pairs_ = 0;
  double rate_hz_ = 0;
  bool pairs_flow_ = true;
};

}  // namespace fabmark::control
