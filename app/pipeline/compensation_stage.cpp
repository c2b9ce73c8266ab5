// SPDX-License-Identifier: MIT
#include "app/pipeline/compensation_stage.hpp"

#include "app/pipeline/frame_convert.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace fabmark::pipeline {

Result<std::unique_ptr<CompensationStage>> CompensationStage::create(const geometry::TriangleMesh& mesh,
                                                                     const compensation::PixelMap& map,
                                                                     const compensation::ColourMixing& mixing,
                                                                     const CompensationStageConfig& config) {
  auto comp = compensation::Compensator::create(map, mixing, config.options);
  if (!comp) return comp.status();
  auto stage = std::unique_ptr<CompensationStage>(new CompensationStage(mesh, map, std::move(*comp), config));
  if (Status s = stage->can_show(config.texture); !s) return s;
  return stage;
}

CompensationStage::CompensationStage(const geometry::TriangleMesh& mesh, const compensation::PixelMap& map,
                                     compensation::Compensator comp, const CompensationStageConfig& config)
    : config_(config),
      model_(mesh, config.layout, config.appearance),
      renderer_(config.rgb, render::MarkerShading{false, 2}),
      uvs_(mesh),
      sources_{config.textures.get(), &uvs_, config.rgb_from_left},
      map_(map),
      comp_(std::move(comp)),
      // Surface memory: voxels of about two RGB pixels at the working distance (0.24
      // mm a pixel at 850 mm), so a point seen again after a move finds its voxel
      // filled; the printed prior keeps the markers' edges sharper than that.
      keying_{config.memory == CompensationStageConfig::ReflectanceMemory::surface
                  ? compensation::SurfaceKeying{Eigen::Vector3f::Constant(-256.f), 0.5f}
                  : compensation::SurfaceKeying{Eigen::Vector3f::Constant(-128.f), 0.25f}},
      target_(config.rgb.height, config.rgb.width, CV_8UC3, cv::Scalar::all(0)),
      // Background everywhere at first (no surface: +inf, key 0): render_target then
      // writes only where a surface is or was, and the merge of several objects
      // reads the rest as background.
      distance_(config.rgb.height, config.rgb.width, CV_32F, cv::Scalar::all(std::numeric_limits<float>::infinity())),
      keys_(config.rgb.height, config.rgb.width, CV_32S, cv::Scalar::all(0)),
      projector_rgb_(map.projector_height, map.projector_width, CV_8UC3, cv::Scalar::all(0)),
      capture_(config.rgb.height, config.rgb.width, CV_8UC3, cv::Scalar::all(0)),
      rows_(static_cast<std::size_t>(map.projector_height)),
      frame_lit_(static_cast<std::size_t>(map.projector_height)) {
  for (LitRows& b : buffer_lit_) b = LitRows(map.projector_height, map.projector_width);
  view_.resize(config.rgb.width, config.rgb.height);
  error_log_.reserve(kErrorLog);
  const geometry::Bounds bounds = mesh.bounds();
  mesh_z_min_ = bounds.min.z();
  mesh_z_max_ = bounds.max.z();
  config_.texture.fit_to(mesh_z_min_, mesh_z_max_);
  if (config.memory == CompensationStageConfig::ReflectanceMemory::model_atlas) {
    atlas_ = std::make_unique<compensation::ReflectanceAtlas>(config.atlas_capacity_log2);
    comp_.set_atlas(atlas_.get());
  }
  if (config.memory == CompensationStageConfig::ReflectanceMemory::surface) {
    surface_ = std::make_unique<compensation::ReflectanceAtlas>(config.atlas_capacity_log2);
    comp_.set_surface_memory(surface_.get());
    for (Shown& shown : shown_) {
      shown.rgb.create(map.projector_height, map.projector_width, CV_8UC3);
      shown.lit = LitRows(map.projector_height, map.projector_width);
    }
    past_view_.resize(config.rgb.width, config.rgb.height);
    past_target_.create(config.rgb.height, config.rgb.width, CV_8UC3);
    past_target_.setTo(cv::Scalar::all(0));
    past_distance_.create(config.rgb.height, config.rgb.width, CV_32F);
    past_distance_.setTo(cv::Scalar::all(std::numeric_limits<float>::infinity()));
    past_keys_.create(config.rgb.height, config.rgb.width, CV_32S);
    past_keys_.setTo(cv::Scalar::all(0));
    past_rows_.resize(static_cast<std::size_t>(map.projector_height));
  }
  for (std::size_t k = 0; k < config.further.size() && k + 1 < kMaxObjects; ++k)
    further_.push_back(std::make_unique<Further>(config.further[k], config.appearance, config, keying_,
                                                 static_cast<std::uint32_t>(k + 1), config.rgb.width,
                                                 config.rgb.height));
  fit_further_textures();
  // One table lookup per byte on the frame path, identity when the projector is linear.
  for (std::size_t c = 0; c < 3; ++c) {
    for (std::size_t k = 0; k < 256; ++k) {
      linearise_[c][k] = config.linearise ? (*config.linearise)[c][k] : static_cast<std::uint8_t>(k);
    }
  }
}

CompensationStage::Further::Further(const CompensationStageConfig::FurtherObject& object,
                                    markers::Appearance appearance, const CompensationStageConfig& config,
                                    const compensation::SurfaceKeying& base, std::uint32_t index, int width, int height)
    : model(object.mesh, object.layout, appearance),
      uvs(object.mesh),
      sources{config.textures.get(), &uvs, config.rgb_from_left},
      keying{base.origin, base.voxel_mm, index},
      target(height, width, CV_8UC3, cv::Scalar::all(0)),
      distance(height, width, CV_32F),
      keys(height, width, CV_32S) {
  const geometry::Bounds b = object.mesh.bounds();
  z_min = b.min.z();
  z_max = b.max.z();
  view.resize(width, height);
}

void CompensationStage::fit_further_textures() {
  for (auto& f : further_) {
    f->texture = config_.texture;
    f->texture.fit_to(f->z_min, f->z_max);
  }
}

bool CompensationStage::render_objects(std::span<const geometry::RigidTransform> model_to_rgb,
                                       std::span<const char> shown, render::SurfaceBuffer& view, cv::Mat& target,
                                       cv::Mat& distance, cv::Mat& keys, cv::Rect* written, cv::Rect& cover) {
  // The first object not shown is rendered nowhere (behind the camera): an empty
  // view, whose target clears what the planes held.
  const geometry::RigidTransform nowhere{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -1e7)};
  renderer_.render(model_, shown[0] ? model_to_rgb[0] : nowhere, view);
  const compensation::ModelView mv = model_view(view);
  if (!compensation::render_target(mv, config_.rgb, config_.texture, keying_, target, distance, keys, sources_, written)
           .is_ok())
    return false;
  cover = mv.cover;
  const cv::Rect image(0, 0, view.width, view.height);
  for (std::size_t k = 0; k < further_.size() && k + 1 < shown.size(); ++k) {
    if (!shown[k + 1]) continue;
    Further& f = *further_[k];
    renderer_.render(f.model, model_to_rgb[k + 1], f.view);
    const compensation::ModelView fv = model_view(f.view);
    // A texture this object cannot show (an image without its UVs) leaves it dark.
    if (!compensation::render_target(fv, config_.rgb, f.texture, f.keying, f.target, f.distance, f.keys, f.sources,
                                     &f.written)
             .is_ok())
      continue;
    const cv::Rect area = fv.cover & image;
    for (int y = area.y; y < area.y + area.height; ++y) {
      const float* fd = f.distance.ptr<float>(y);
      float* d = distance.ptr<float>(y);
      for (int x = area.x; x < area.x + area.width; ++x) {
        if (!(fd[x] < d[x])) continue;  // +inf where no surface: the nearer surface stays
        const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(view.width) + x;
        d[x] = fd[x];
        std::memcpy(target.ptr<std::uint8_t>(y) + 3 * x, f.target.ptr<std::uint8_t>(y) + 3 * x, 3);
        keys.ptr<std::int32_t>(y)[x] = f.keys.ptr<std::int32_t>(y)[x];
        view.cos_incidence[i] = f.view.cos_incidence[i];
        view.albedo_visible[i] = f.view.albedo_visible[i];
      }
    }
    cover = cover.empty() ? fv.cover : (cover | fv.cover);
  }
  if (written != nullptr) *written = cover;
  return true;
}

Status CompensationStage::can_show(const compensation::SurfaceTexture& texture) const noexcept {
  if (texture.image < 0) return Status::ok();
  if (config_.textures == nullptr || config_.textures->at(texture.image) == nullptr)
    return Status::error(ErrorCode::invalid_argument, "texture: image slot %d is not loaded in the stage's library",
                         texture.image);
  for (std::size_t k = 0; k < further_.size(); ++k) {
    if (!further_[k]->uvs.has_uvs())
      return Status::error(ErrorCode::invalid_argument,
                           "texture %s: further object %zu's mesh has no texture coordinates to map an image by; "
                           "choose a procedural texture",
                           config_.textures->image_path(texture.image), k + 1);
  }
  if (!uvs_.has_uvs())
    return Status::error(ErrorCode::invalid_argument,
                         "texture %s: the object's mesh has no texture coordinates to map an image by (OBJ vt, or "
                         "PLY s, t per vertex); choose a procedural texture or a mesh with UVs",
                         config_.textures->image_path(texture.image));
  return Status::ok();
}

Status CompensationStage::choose_texture(const compensation::SurfaceTexture& texture) noexcept {
  if (Status s = can_show(texture); !s) return s;  // the frame path keeps the texture it has
  compensation::SurfaceTexture fitted = texture;
  fitted.fit_to(mesh_z_min_, mesh_z_max_);
  texture_requests_.publish(fitted);
  return Status::ok();
}

void CompensationStage::project(const PoseSample& pose, bool neutral, const hal::BackBuffer& out) {
  project_objects(std::span(&pose, 1), neutral, out);
}

void CompensationStage::project_objects(std::span<const PoseSample> poses, bool neutral, const hal::BackBuffer& out) {
  // A new texture takes effect at this frame; A, learnt per surface point, stays
  // (it is the object's reflectance, not the texture's).
  compensation::SurfaceTexture requested;
  std::uint64_t version = 0;
  bool changed = frames_ == 0;
  if (texture_requests_.read(requested, &version) && version != texture_version_) {
    config_.texture = requested;
    texture_version_ = version;
    fit_further_textures();
    changed = true;
  }
  if (const bool on = compensating_request_.load(std::memory_order_relaxed); on != compensating_) {
    compensating_ = on;
    changed = true;
  }
  if (changed) shown_look_.publish({config_.texture, compensating_, frames_, texture_version_});
  ++frames_;
  // The objects drawn: those with a pose, of those the stage was made for.
  const std::size_t objects = std::min(poses.size(), 1 + further_.size());
  std::array<char, kMaxObjects> drawn{};
  std::array<geometry::RigidTransform, kMaxObjects> to_rgb;
  bool have_pose = false;
  for (std::size_t k = 0; k < objects; ++k) {
    drawn[k] = !neutral && (poses[k].state == TrackState::tracking || poses[k].state == TrackState::held) ? 1 : 0;
    if (drawn[k]) to_rgb[k] = config_.rgb_from_left * poses[k].pose();
    have_pose = have_pose || drawn[k] != 0;
  }
  target_valid_ = false;
  const MonoNs t0 = monotonic_now_ns();
  MonoNs t1 = t0;
  if (have_pose) {
    target_display_ns_ = poses[0].display_ns;
    compensation::StepStats stats;
    cv::Rect cover;
    if (render_objects(std::span(to_rgb.data(), objects), std::span(drawn.data(), objects), view_, target_, distance_,
                       keys_, &target_written_, cover)) {
      // Headers over the renderer's planes: no copy, no allocation. cos(incidence)
      // is the foreshortening the compensator divides out; the printed reflectance
      // is A(0)'s prior.
      const cv::Mat cos(view_.height, view_.width, CV_32F, view_.cos_incidence.data());
      const cv::Mat prior = config_.layout.markers.empty()
                                ? cv::Mat()
                                : cv::Mat(view_.height, view_.width, CV_32F, view_.albedo_visible.data());
      const cv::Rect roi =
          compensation::surface_roi(distance_, map_.projector_of_camera, map_.projector_width, rows_, 2, cover);
      t1 = monotonic_now_ns();
      target_valid_ =
          comp_
              .step({have_capture_ && !surface_ && compensating_ ? capture_ : cv::Mat(), target_, distance_,
                     config_.memory == CompensationStageConfig::ReflectanceMemory::camera_kept ? cv::Mat() : keys_, roi,
                     cos, rows_, prior},
                    projector_rgb_, stats)
              .is_ok();
      // Each capture is learnt from once: with a camera slower than the projector,
      // the frames between its captures must not take the same capture for the
      // view of their own projection again.
      have_capture_ = false;
    } else {
      t1 = monotonic_now_ns();
    }
  }
  if (target_valid_) {
    const auto lit = comp_.lit_rows();
    std::copy(lit.begin(), lit.end(), frame_lit_.begin());
    if (!compensating_) write_target_as_is();
  } else {
    // Neutral: the projector shows black. Only what the frame lit needs clearing.
    for (std::size_t y = 0; y < frame_lit_.size(); ++y) {
      const compensation::ColumnSpan s = frame_lit_[y];
      if (!s.empty())
        std::memset(projector_rgb_.ptr<std::uint8_t>(static_cast<int>(y)) + 3 * s.x0, 0,
                    3 * static_cast<std::size_t>(s.x1 - s.x0));
      frame_lit_[y] = {};
    }
  }
  const MonoNs t2 = monotonic_now_ns();
  if (surface_) {  // kept for pairing with the captures of its exposure (learn_from)
    Shown& shown = shown_[shown_next_ % kShownHistory];
    shown.lit.copy(frame_lit_, projector_rgb_.cols, [&](int y, int x0, int x1) {
      std::memcpy(shown.rgb.ptr<std::uint8_t>(y) + 3 * x0, projector_rgb_.ptr<std::uint8_t>(y) + 3 * x0,
                  3 * static_cast<std::size_t>(x1 - x0));
    });
    shown.objects = objects;
    for (std::size_t k = 0; k < objects; ++k) {
      shown.poses[k] = poses[k];
      if (!target_valid_ || !drawn[k]) shown.poses[k].state = TrackState::lost;
    }
    shown.expected_ns = poses[0].display_ns;
    shown.shown_ns = 0;
    shown.drawn = true;
    ++shown_next_;
  }
  // RGB -> XRGB8888 (memory order B, G, R, X), through the projector's inverse
  // response when it was measured (the compensator's P is linear light). Only the
  // columns this frame lights and those this buffer held light in; a buffer seen
  // for the first time (or beyond the few a driver has) is written whole.
  const int w = std::min(out.width, projector_rgb_.cols), h = std::min(out.height, projector_rgb_.rows);
  const auto& lut = linearise_;
  const auto write = [&](int y, int x0, int x1) {
    const std::uint8_t* src = projector_rgb_.ptr<std::uint8_t>(y);
    auto* dst = reinterpret_cast<std::uint8_t*>(out.line(y));
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t r = src[3 * x + 0], g = src[3 * x + 1], b = src[3 * x + 2];
      dst[4 * x + 0] = lut[2][b];
      dst[4 * x + 1] = lut[1][g];
      dst[4 * x + 2] = lut[0][r];
      dst[4 * x + 3] = 0;
    }
  };
  const bool known = out.index >= 0 && static_cast<std::size_t>(out.index) < buffer_lit_.size() &&
                     out.width == projector_rgb_.cols && out.height == projector_rgb_.rows;
  if (known) {
    buffer_lit_[static_cast<std::size_t>(out.index)].copy(frame_lit_, w, write);
  } else {
    for (int y = 0; y < h; ++y) write(y, 0, w);
  }
  const MonoNs t3 = monotonic_now_ns();
  if (have_pose) times_.render_ms.add(t1 - t0);
  times_.compensate_ms.add(t2 - t1 + pending_learn_ns_);
  pending_learn_ns_ = 0;
  times_.output_ms.add(t3 - t2);
}

void CompensationStage::write_target_as_is() noexcept {
  const auto& of_projector = map_.camera_of_projector;
  const int cw = map_.camera_width;
  for (std::size_t y = 0; y < frame_lit_.size(); ++y) {
    const compensation::ColumnSpan s = frame_lit_[y];
    auto* out = projector_rgb_.ptr<std::uint8_t>(static_cast<int>(y));
    for (int x = s.x0; x < s.x1; ++x) {
      const std::int32_t c =
          of_projector[y * static_cast<std::size_t>(map_.projector_width) + static_cast<std::size_t>(x)];
      std::uint8_t* px = out + 3 * x;
      if (c < 0 || !std::isfinite(distance_.at<float>(c / cw, c % cw))) {
        px[0] = px[1] = px[2] = 0;
        continue;
      }
      const std::uint8_t* t = target_.ptr<std::uint8_t>(c / cw) + 3 * (c % cw);
      px[0] = t[0];
      px[1] = t[1];
      px[2] = t[2];
    }
  }
}

void CompensationStage::presented(MonoNs vblank_ns) {
  if (surface_ && shown_next_ > 0) shown_[(shown_next_ - 1) % kShownHistory].shown_ns = vblank_ns;
}

void CompensationStage::observe(const hal::FrameView& rgb) {
  // A frame of the wrong size or format is counted, never read: assembly checked
  // the camera's mode (rgb_format_supported), so a count here means it changed.
  if (rgb.width != capture_.cols || rgb.height != capture_.rows || !to_rgb8(rgb, capture_)) {
    rejected_frames_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  have_capture_ = true;
  if (surface_) {
    const MonoNs t0 = monotonic_now_ns();
    (learn_from(rgb) ? paired_frames_ : unpaired_frames_).fetch_add(1, std::memory_order_relaxed);
    const MonoNs learnt = monotonic_now_ns() - t0;
    times_.learn_ms.add(learnt);
    pending_learn_ns_ += learnt;  // the next frame's compensation time
    return;
  }
  if (target_valid_) measure_error(target_, distance_, target_written_);
}

compensation::ModelView CompensationStage::model_view(const render::SurfaceBuffer& view) const noexcept {
  // A view with no surface (an object out of the image, or the first object drawn
  // nowhere while only further ones are shown) still has a known cover: any
  // rectangle holds its no pixels, and an empty one would mean "unknown" and make
  // the target pass read the whole image every frame.
  const cv::Rect roi(view.roi_x0, view.roi_y0, view.roi_x1 - view.roi_x0, view.roi_y1 - view.roi_y0);
  return {view.width,       view.height,     view.triangle,    view.distance,
          view.point_model, view.normal_cam, renderer_.rays(), roi.empty() ? cv::Rect(0, 0, 1, 1) : roi};
}

bool CompensationStage::learn_from(const hal::FrameView& rgb) {
  // The exposure [t0, t1) and the frames on screen at its start and end: the one
  // shown last at or before each instant (a vblank is when a frame starts).
  const MonoNs t0 = rgb.exposure_start_ns;
  const MonoNs length = rgb.exposure_ns > 0 ? rgb.exposure_ns : config_.rgb_exposure_ns;
  const MonoNs t1 = t0 + std::max<MonoNs>(length, 1);
  const MonoNs middle = t0 + (t1 - t0) / 2;
  const auto on_screen_at = [&](MonoNs t) -> const Shown* {
    const Shown* best = nullptr;
    for (const Shown& s : shown_)
      if (s.drawn && s.shown_ns != 0 && s.shown_ns <= t && (best == nullptr || s.shown_ns > best->shown_ns)) best = &s;
    return best;
  };
  const auto shown_after = [&](MonoNs t) -> const Shown* {
    const Shown* best = nullptr;
    for (const Shown& s : shown_)
      if (s.drawn && s.shown_ns > t && (best == nullptr || s.shown_ns < best->shown_ns)) best = &s;
    return best;
  };
  const Shown* first = on_screen_at(t0);
  const Shown* last = on_screen_at(t1 - 1);
  const Shown* at_middle = on_screen_at(middle);
  if (at_middle == nullptr || first == nullptr) return false;
  // Two frames when the exposure straddles one vblank; a longer exposure than a
  // period is taken as the frame of its middle alone.
  float first_share = 1.f;
  const Shown* second = nullptr;
  if (last != first && shown_after(first->shown_ns) == last) {
    second = last;
    first_share = static_cast<float>(static_cast<double>(last->shown_ns - t0) / static_cast<double>(t1 - t0));
  } else if (last != first) {
    first = at_middle;
  }
  // Only frames drawn for a pose measured lately: a pose held on while tracking is
  // lost goes stale as the object moves on, and learning against it would write A
  // onto the wrong surface points, where it stays (measured: 0.25 m/s with half the
  // IR pairs lost). 50 ms: the loop's normal gap between pairs, with margin.
  constexpr MonoNs kFreshPose = 50'000'000;
  const auto fresh = [](const Shown& s, std::size_t k) {
    if (k >= s.objects) return false;
    const PoseSample& p = s.poses[k];
    return p.state == TrackState::tracking ||
           (p.state == TrackState::held && s.expected_ns - p.exposure_ns <= kFreshPose);
  };
  // Every object drawn at the exposure's middle must be fresh in each frame the
  // exposure saw: one that is not would have its A learnt on the wrong points, or
  // (left out) let the capture of it be taken for an object behind it.
  const std::size_t objects = std::min(at_middle->objects, 1 + further_.size());
  std::array<char, kMaxObjects> drawn{};
  bool any = false;
  for (std::size_t k = 0; k < objects; ++k) {
    if (at_middle->poses[k].state == TrackState::lost) continue;
    if (!fresh(*at_middle, k) || !fresh(*first, k) || (second != nullptr && !fresh(*second, k))) return false;
    drawn[k] = 1;
    any = true;
  }
  if (!any) return false;
  // Each object's pose at the exposure's middle, the moment the capture shows:
  // between the poses of the two frames drawn for the instants round it (each for
  // the middle of the period it is lit, PoseSample::display_ns; the vblank it was
  // shown from when that is unknown).
  const auto drawn_for = [](const Shown& s) { return s.expected_ns != 0 ? s.expected_ns : s.shown_ns; };
  const Shown* before = nullptr;
  const Shown* after = nullptr;
  for (const Shown& s : shown_) {
    if (!s.drawn || s.shown_ns == 0) continue;
    if (drawn_for(s) <= middle && (before == nullptr || drawn_for(s) > drawn_for(*before))) before = &s;
    if (drawn_for(s) > middle && (after == nullptr || drawn_for(s) < drawn_for(*after))) after = &s;
  }
  std::array<geometry::RigidTransform, kMaxObjects> to_rgb;
  for (std::size_t k = 0; k < objects; ++k) {
    if (!drawn[k]) continue;
    geometry::RigidTransform pose = at_middle->poses[k].pose();
    if (before != nullptr && after != nullptr && fresh(*before, k) && fresh(*after, k)) {
      pose = before->poses[k].pose();
      const double u = static_cast<double>(middle - drawn_for(*before)) /
                       static_cast<double>(drawn_for(*after) - drawn_for(*before));
      const geometry::RigidTransform b = after->poses[k].pose();
      const Eigen::Quaterniond qa(pose.R), qb(b.R);
      pose.R = qa.slerp(u, qb).toRotationMatrix();
      pose.t = (1 - u) * pose.t + u * b.t;
    }
    to_rgb[k] = config_.rgb_from_left * pose;
  }
  cv::Rect cover;
  if (!render_objects(std::span(to_rgb.data(), objects), std::span(drawn.data(), objects), past_view_, past_target_,
                      past_distance_, past_keys_, &past_written_, cover))
    return false;
  compensation::Observation o;
  o.capture = capture_;
  o.distance_mm = past_distance_;
  o.surface_key = past_keys_;
  o.cos_incidence = cv::Mat(past_view_.height, past_view_.width, CV_32F, past_view_.cos_incidence.data());
  if (!config_.layout.markers.empty())
    o.reflectance_prior = cv::Mat(past_view_.height, past_view_.width, CV_32F, past_view_.albedo_visible.data());
  o.roi =
      compensation::surface_roi(past_distance_, map_.projector_of_camera, map_.projector_width, past_rows_, 2, cover);
  o.shown[0] = first->rgb;
  if (second != nullptr) o.shown[1] = second->rgb;
  o.first_share = first_share;
  compensation::LearnStats stats;
  if (!comp_.learn(o, stats).is_ok()) return false;
  measure_error(past_target_, past_distance_, past_written_);
  return true;
}

void CompensationStage::measure_error(const cv::Mat& target, const cv::Mat& distance, const cv::Rect& cover) {
  // Error over the object's pixels that a projector pixel reaches (as the eval);
  // the object lies inside `cover`.
  double sum = 0;
  std::size_t n = 0;
  const cv::Rect area = cover & cv::Rect(0, 0, capture_.cols, capture_.rows);
  const auto* c = capture_.ptr<std::uint8_t>();
  const auto* t = target.ptr<std::uint8_t>();
  const auto* d = distance.ptr<float>();
  for (int y = area.y; y < area.y + area.height; ++y) {
    for (int x = area.x; x < area.x + area.width; ++x) {
      const std::size_t i =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(capture_.cols) + static_cast<std::size_t>(x);
      if (!(d[i] > 0 && std::isfinite(d[i])) || map_.projector_of_camera[i] < 0) continue;
      sum +=
          std::abs(c[3 * i] - t[3 * i]) + std::abs(c[3 * i + 1] - t[3 * i + 1]) + std::abs(c[3 * i + 2] - t[3 * i + 2]);
      ++n;
    }
  }
  if (n > 0) {
    const double e = sum / (3.0 * static_cast<double>(n));
    last_error_.store(e, std::memory_order_relaxed);
    error_sum_.store(error_sum_.load(std::memory_order_relaxed) + e, std::memory_order_relaxed);  // one writer
    error_count_.fetch_add(1, std::memory_order_relaxed);
    if (error_log_.size() < kErrorLog) error_log_.push_back(static_cast<float>(e));  // within the reserve
  }
}

}  // namespace fabmark::pipeline
