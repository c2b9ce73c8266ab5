// SPDX-License-Identifier: MIT
#include "app/control/appliance_control.hpp"

#include <utility>

#include "platform/clock.hpp"

namespace fabmark::control {

ApplianceControl::ApplianceControl(ApplianceControlParts parts) : parts_(std::move(parts)), chosen_(parts_.texture) {
  sample_ns_ = monotonic_now_ns();
  sample_frames_ = parts_.appliance->progress();
  sample_pairs_ = parts_.appliance->pairs_captured();
}

LoopStatus ApplianceControl::status() {
  constexpr MonoNs kSecond = 1'000'000'000;
  const pipeline::Appliance& a = *parts_.appliance;
  LoopStatus s;
  const MonoNs now = monotonic_now_ns();
  s.frames = a.progress();
  const std::uint64_t pairs = a.pairs_captured();
  if (now - sample_ns_ >= kSecond) {
    rate_hz_ = static_cast<double>(s.frames - sample_frames_) / (static_cast<double>(now - sample_ns_) * 1e-9);
    pairs_flow_ = pairs > sample_pairs_;
    sample_ns_ = now;
    sample_frames_ = s.frames;
    sample_pairs_ = pairs;
  }
  s.frame_rate_hz = rate_hz_;
  s.ir_pairs_flow = pairs_flow_;
  pipeline::PoseSample pose;
  if (a.latest_pose(pose)) {
    s.pose_age_s = static_cast<double>(now - pose.exposure_ns) * 1e-9;
    s.pose_found = now - pose.exposure_ns < kSecond;
    s.state = !s.pose_found ? "lost" : pose.state == pipeline::TrackState::tracking ? "tracking" : "held";
    s.markers = pose.markers;
  }
  return s;
}

double ApplianceControl::compensation_error() const {
  return parts_.stage != nullptr ? parts_.stage->last_error() : -1.0;
}

bool ApplianceControl::shown(pipeline::ShownLook& out) const {
  return parts_.stage != nullptr && parts_.stage->shown(out);
}

Status ApplianceControl::choose(const compensation::SurfaceTexture& texture, bool compensating) {
  if (parts_.stage == nullptr)
    return Status::error(ErrorCode::unsupported, "the loop runs without the compensation stage");
  if (Status s = parts_.stage->choose_texture(texture); !s) return s;
  parts_.stage->set_compensating(compensating);
  chosen_ = texture;
  compensating_ = compensating;
  return Status::ok();
}

std::vector<UploadedTexture> ApplianceControl::textures() const {
  std::vector<UploadedTexture> out;
  if (!parts_.textures) return out;
  for (int k = 0; k < parts_.textures->size(); ++k) {
    const std::string path = parts_.textures->image_path(k);
    const auto slash = path.rfind('/');
    out.push_back({k, slash == std::string::npos ? path : path.substr(slash + 1)});
  }
  return out;
}

Result<int> ApplianceControl::load_texture(const std::string& path) {
  if (!parts_.textures) return Status::error(ErrorCode::unsupported, "the loop was started without a texture library");
  return parts_.textures->load(path);
}

bool ApplianceControl::ir_thumbnail(pipeline::Thumbnail& out) { return parts_.live != nullptr && parts_.live->ir(out); }

bool ApplianceControl::projector_thumbnail(pipeline::Thumbnail& out) {
  return parts_.live != nullptr && parts_.live->projector(out);
}

}  // namespace fabmark::control
