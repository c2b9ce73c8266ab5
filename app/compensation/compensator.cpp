// SPDX-License-Identifier: MIT
#include "app/compensation/compensator.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace fabmark::compensation {

const char* to_string(Method m) noexcept { return m == Method::previous ? "previous" : "proposed"; }

Result<Compensator> Compensator::create(const PixelMap& map, const ColourMixing& mixing,
                                        const CompensatorOptions& options) {
  FABMARK_TRY(map.validate());
  FABMARK_TRY(mixing.validate());
  if (mixing.width != map.camera_width || mixing.height != map.camera_height) {
    return Status::error(ErrorCode::invalid_argument,
                         "compensator: colour mixing is %dx%d but the pixel map's camera is %dx%d", mixing.width,
                         mixing.height, map.camera_width, map.camera_height);
  }
  if (!(options.min_reflectance > 0) || !(options.max_reflectance > options.min_reflectance) ||
      !(options.max_step_ratio >= 1) || !(options.initial_reflectance > 0) || !(options.min_radiance > 0)) {
    return Status::error(ErrorCode::invalid_argument,
                         "compensator: reflectance bounds [%g, %g], A(0) %g, step ratio %g, min radiance %g",
                         static_cast<double>(options.min_reflectance), static_cast<double>(options.max_reflectance),
                         static_cast<double>(options.initial_reflectance), static_cast<double>(options.max_step_ratio),
                         static_cast<double>(options.min_radiance));
  }
  Compensator c;
  c.options_ = options;
  c.projector_width_ = map.projector_width;
  c.projector_height_ = map.projector_height;
  c.camera_width_ = map.camera_width;
  c.camera_height_ = map.camera_height;
  c.plane_distance_ = static_cast<float>(mixing.plane_distance_mm);
  const auto np = map.camera_of_projector.size();
  c.pixels_.assign(np, Pixel{});
  c.models_.assign(np, PixelModel{});
  c.state_.assign(np, PixelState{});
  // One fixed-point scale for every matrix: the largest entry of V, V^-1 and E
  // maps to 30000 of int16's 32767.
  float largest = 1e-6f;
  std::vector<Eigen::Matrix3f> inverses(np, Eigen::Matrix3f::Zero());
  for (std::size_t j = 0; j < np; ++j) {
    const std::int32_t cam = map.camera_of_projector[j];
    if (cam < 0 || mixing.valid[static_cast<std::size_t>(cam)] == 0) continue;
    const auto ci = static_cast<std::size_t>(cam);
    inverses[j] = mixing.V[ci].inverse();
    largest = std::max({largest, inverses[j].cwiseAbs().maxCoeff(), (inverses[j] * mixing.E[ci]).cwiseAbs().maxCoeff(),
                        mixing.V[ci].cwiseAbs().maxCoeff(), mixing.E[ci].cwiseAbs().maxCoeff()});
  }
  c.matrix_scale_ = 30000.f / largest;
  const auto fix = [&](float v) { return static_cast<std::int16_t>(std::lround(v * c.matrix_scale_)); };
  for (std::size_t j = 0; j < np; ++j) {
    const std::int32_t cam = map.camera_of_projector[j];
    if (cam < 0 || mixing.valid[static_cast<std::size_t>(cam)] == 0) continue;
    const auto ci = static_cast<std::size_t>(cam);
    const Eigen::Matrix3f& V = mixing.V[ci];
    const Eigen::Vector3f v_inv_e = inverses[j] * mixing.E[ci];
    Pixel& p = c.pixels_[j];
    p.camera = cam;
    p.inv_calibration_distance = 1.f / mixing.distance_mm[ci];
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) {
        p.v_inv[3 * r + k] = fix(inverses[j](r, k));
        c.models_[j].v[3 * r + k] = fix(V(r, k));
      }
      p.v_inv_e[r] = fix(v_inv_e[r]);
      c.models_[j].e[r] = fix(mixing.E[ci][r]);
    }
  }
  c.reciprocal_.resize(65536);
  c.reciprocal_[0] = 0.f;  // never read: A and the predicted light are bounded away from 0 before use
  for (std::size_t v = 1; v < c.reciprocal_.size(); ++v) c.reciprocal_[v] = 1.f / static_cast<float>(v);
  c.reset();
  return c;
}

void Compensator::reset() noexcept {
  const auto a0 = static_cast<std::uint16_t>(std::lround(options_.initial_reflectance * kFixed));
  for (auto& s : state_) {
    s = PixelState{};
    std::fill(std::begin(s.a), std::end(s.a), a0);
  }
  previous_roi_ = cv::Rect();
}

Eigen::Vector3f Compensator::reflectance(int projector_index) const noexcept {
  const auto& s = state_[static_cast<std::size_t>(projector_index)];
  return Eigen::Vector3f(s.a[0], s.a[1], s.a[2]) / kFixed;
}

Status Compensator::check(const CompensationFrame& f, const cv::Mat& out) const noexcept {
  const cv::Size cam(camera_width_, camera_height_);
  if (f.target.type() != CV_8UC3 || f.target.size() != cam)
    return Status::error(ErrorCode::invalid_argument, "compensator: target must be %dx%d CV_8UC3", cam.width,
                         cam.height);
  if (f.distance_mm.type() != CV_32F || f.distance_mm.size() != cam)
    return Status::error(ErrorCode::invalid_argument, "compensator: distance must be %dx%d CV_32F", cam.width,
                         cam.height);
  if (!f.capture.empty() && (f.capture.type() != CV_8UC3 || f.capture.size() != cam))
    return Status::error(ErrorCode::invalid_argument, "compensator: capture must be %dx%d CV_8UC3", cam.width,
                         cam.height);
  if (!f.surface_key.empty() && (f.surface_key.type() != CV_32S || f.surface_key.size() != cam))
    return Status::error(ErrorCode::invalid_argument, "compensator: surface key must be %dx%d CV_32S", cam.width,
                         cam.height);
  if (options_.foreshortening && options_.method == Method::proposed &&
      (f.cos_incidence.type() != CV_32F || f.cos_incidence.size() != cam || !f.cos_incidence.isContinuous()))
    return Status::error(ErrorCode::invalid_argument, "compensator: foreshortening needs a %dx%d CV_32F cos_incidence",
                         cam.width, cam.height);
  if (out.type() != CV_8UC3 || out.cols != projector_width_ || out.rows != projector_height_)
    return Status::error(ErrorCode::invalid_argument, "compensator: projector frame must be %dx%d CV_8UC3",
                         projector_width_, projector_height_);
  if (!f.target.isContinuous() || !f.distance_mm.isContinuous() || (!f.capture.empty() && !f.capture.isContinuous()) ||
      (!f.surface_key.empty() && !f.surface_key.isContinuous()))
    return Status::error(ErrorCode::invalid_argument, "compensator: camera-sized inputs must be continuous");
  return Status::ok();
}

Status Compensator::step(const CompensationFrame& frame, cv::Mat& out, StepStats& stats) noexcept {
  FABMARK_TRY(check(frame, out));
  stats = StepStats{};
  const cv::Rect full(0, 0, projector_width_, projector_height_);
  const cv::Rect roi = frame.roi.empty() ? full : (frame.roi & full);

  // Black where the last step lit and this one will not look.
  for (int y = previous_roi_.y; y < previous_roi_.y + previous_roi_.height; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    for (int x = previous_roi_.x; x < previous_roi_.x + previous_roi_.width; ++x) {
      if (roi.contains(cv::Point(x, y))) continue;
      row[3 * x] = row[3 * x + 1] = row[3 * x + 2] = 0;
    }
  }
  previous_roi_ = roi;

  const auto* capture = frame.capture.empty() ? nullptr : frame.capture.ptr<std::uint8_t>();
  const auto* target = frame.target.ptr<std::uint8_t>();
  const auto* distance = frame.distance_mm.ptr<float>();
  const auto* keys = frame.surface_key.empty() ? nullptr : frame.surface_key.ptr<std::int32_t>();
  const bool proposed = options_.method == Method::proposed;
  const float* cos_t = proposed && options_.foreshortening ? frame.cos_incidence.ptr<float>() : nullptr;
  const float min_cos = options_.min_cos;
  const float a0 = std::round(options_.initial_reflectance * kFixed);
  // Bounds in fixed point; the top stays below kNoRadiance's value.
  const float a_min = std::max(1.f, options_.min_reflectance * kFixed);
  const float a_max = std::min(65534.f, options_.max_reflectance * kFixed);
  const float ratio = options_.max_step_ratio;
  const float inv_ratio = 1.f / ratio;
  const float sat = static_cast<float>(options_.saturation_level);
  const float min_radiance = options_.min_radiance * kFixed;
  const float unscale = 1.f / matrix_scale_;
  constexpr float kInv255 = 1.f / 255.f;
  const float* reciprocal = reciprocal_.data();
  const std::size_t atlas_phase = step_count_++ % kAtlasStride;

  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const auto j =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(projector_width_) + static_cast<std::size_t>(x);
      const Pixel& px = pixels_[j];
      std::uint8_t* o = row + 3 * x;
      if (px.camera < 0) {
        o[0] = o[1] = o[2] = 0;
        continue;
      }
      const auto c = static_cast<std::size_t>(px.camera);
      PixelState& st = state_[j];
      const float dt = distance[c];
      const auto key = keys != nullptr ? static_cast<std::uint32_t>(keys[c]) : 1u;
      const bool surface = dt > 0.f && dt < 1e30f && key != 0;
      if (!surface && st.radiance[0] == kNoRadiance) {  // dark before and now: nothing to learn or light
        o[0] = o[1] = o[2] = 0;
        continue;
      }

      // Eq. (4), A(t) = A(t-1) C(t) / C, written against the light predicted for the
      // projection actually shown (equal to C / A(t-1) unless P was clamped).
      float a[3] = {static_cast<float>(st.a[0]), static_cast<float>(st.a[1]), static_cast<float>(st.a[2])};
      if (capture != nullptr && st.radiance[0] != kNoRadiance) {
        const std::uint8_t* ct = capture + 3 * c;
        bool clipped = false;
        for (int k = 0; k < 3; ++k) {
          if (static_cast<float>(st.radiance[k]) < min_radiance) continue;  // unlit: A is not observable
          const float measured = ct[k];
          // A in fixed point: (measured / 255) / (radiance / kFixed) * kFixed.
          float e = measured * (kInv255 * kFixed * kFixed) * reciprocal[st.radiance[k]];
          // A clipped capture only bounds A from below.
          if (measured >= sat) {
            e = std::max(e, a[k]);
            clipped = true;
          }
          e = std::clamp(e, a[k] * inv_ratio, a[k] * ratio);
          a[k] = std::clamp(e, a_min, a_max);
        }
        stats.saturated += clipped ? 1 : 0;
        for (int k = 0; k < 3; ++k) st.a[k] = static_cast<std::uint16_t>(a[k] + 0.5f);
        // Write-back to the atlas: where the surface under the pixel changes (below),
        // and otherwise for one pixel in kAtlasStride per step, so a steady scene costs
        // 1/kAtlasStride of the random writes and the atlas is at most that many
        // steps behind when the object moves.
        if (atlas_ != nullptr && st.key != 0 && (j % kAtlasStride) == atlas_phase) {
          const float stored[3] = {a[0] / kFixed, a[1] / kFixed, a[2] / kFixed};
          atlas_->store(st.key, stored);
        }
      }

      if (!surface) {  // no surface: nothing to light
        if (atlas_ != nullptr && st.key != 0) {
          const float latest[3] = {a[0] / kFixed, a[1] / kFixed, a[2] / kFixed};
          atlas_->store(st.key, latest);
        }
        o[0] = o[1] = o[2] = 0;
        st.radiance[0] = st.radiance[1] = st.radiance[2] = kNoRadiance;
        st.key = 0;
        continue;
      }
      if (key != st.key) {
        if (atlas_ != nullptr && st.key != 0 && st.radiance[0] != kNoRadiance) {
          const float latest[3] = {a[0] / kFixed, a[1] / kFixed, a[2] / kFixed};
          atlas_->store(st.key, latest);
        }
        const float* stored = atlas_ != nullptr ? atlas_->find(key) : nullptr;
        for (int k = 0; k < 3; ++k) {
          a[k] = stored != nullptr ? std::clamp(std::round(stored[k] * kFixed), a_min, a_max) : a0;
          st.a[k] = static_cast<std::uint16_t>(a[k]);
        }
        stats.reset += st.key != 0 ? 1 : 0;
        st.key = key;
      }
      ++stats.lit;

      // Eq. (5) (eq. (3) for the previous method: no distance term).
      const float r = dt * px.inv_calibration_distance;
      float s_inv = proposed ? r * r : 1.f;
      if (cos_t != nullptr) s_inv *= plane_distance_ * px.inv_calibration_distance / std::max(cos_t[c], min_cos);
      const std::uint8_t* tc = target + 3 * c;
      float q[3];  // A^-1 C
      for (int k = 0; k < 3; ++k) q[k] = tc[k] * (kInv255 * kFixed) * reciprocal[st.a[k]];
      float p[3];
      bool clamped = false;
      const float gain = s_inv * unscale;
      for (int k = 0; k < 3; ++k) {
        const float v =
            gain * (static_cast<float>(px.v_inv[3 * k]) * q[0] + static_cast<float>(px.v_inv[3 * k + 1]) * q[1] +
                    static_cast<float>(px.v_inv[3 * k + 2]) * q[2] - static_cast<float>(px.v_inv_e[k]));
        const float pc = std::clamp(v, 0.f, 1.f);
        clamped = clamped || pc != v;
        p[k] = pc;
        o[k] = static_cast<std::uint8_t>(pc * 255.f + 0.5f);
      }
      float radiance[3];
      if (clamped) {
        // The light the clamped projection will give: (d / d(t))^2 V P + E.
        const PixelModel& m = models_[j];
        const float s = unscale / s_inv;
        for (int k = 0; k < 3; ++k) {
          radiance[k] = s * (static_cast<float>(m.v[3 * k]) * p[0] + static_cast<float>(m.v[3 * k + 1]) * p[1] +
                             static_cast<float>(m.v[3 * k + 2]) * p[2]) +
                        static_cast<float>(m.e[k]) * unscale;
        }
        ++stats.clamped;
      } else {
        for (int k = 0; k < 3; ++k) radiance[k] = q[k];
      }
      for (int k = 0; k < 3; ++k) {
        st.radiance[k] = static_cast<std::uint16_t>(std::clamp(radiance[k] * kFixed + 0.5f, 0.f, 65534.f));
      }
    }
  }
  return Status::ok();
}

}  // namespace fabmark::compensation
