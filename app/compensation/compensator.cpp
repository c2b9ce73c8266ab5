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
    return Status::error(ErrorCode::invalid_argument, "compensator: colour mixing is %dx%d but the pixel map's camera is %dx%d",
                         mixing.width, mixing.height, map.camera_width, map.camera_height);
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
  const auto np = map.camera_of_projector.size();
  c.pixels_.assign(np, Pixel{});
  c.models_.assign(np, PixelModel{});
  c.state_.assign(np, PixelState{});
  for (std::size_t j = 0; j < np; ++j) {
    const std::int32_t cam = map.camera_of_projector[j];
    if (cam < 0 || mixing.valid[static_cast<std::size_t>(cam)] == 0) continue;
    const auto ci = static_cast<std::size_t>(cam);
    const Eigen::Matrix3f& V = mixing.V[ci];
    const Eigen::Matrix3f V_inv = V.inverse();
    const Eigen::Vector3f v_inv_e = V_inv * mixing.E[ci];
    Pixel& p = c.pixels_[j];
    p.camera = cam;
    p.calibration_distance = mixing.distance_mm[ci];
    p.calibration_cos = static_cast<float>(mixing.plane_distance_mm) / mixing.distance_mm[ci];
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) {
        p.v_inv[3 * r + k] = V_inv(r, k);
        c.models_[j].v[3 * r + k] = V(r, k);
      }
      p.v_inv_e[r] = v_inv_e[r];
      c.models_[j].e[r] = mixing.E[ci][r];
    }
  }
  c.reset();
  return c;
}

void Compensator::reset() noexcept {
  for (auto& s : state_) {
    s = PixelState{};
    std::fill(std::begin(s.a), std::end(s.a), options_.initial_reflectance);
  }
  previous_roi_ = cv::Rect();
}

Eigen::Vector3f Compensator::reflectance(int projector_index) const noexcept {
  const auto& s = state_[static_cast<std::size_t>(projector_index)];
  return {s.a[0], s.a[1], s.a[2]};
}

Status Compensator::check(const CompensationFrame& f, const cv::Mat& out) const noexcept {
  const cv::Size cam(camera_width_, camera_height_);
  if (f.target.type() != CV_8UC3 || f.target.size() != cam)
    return Status::error(ErrorCode::invalid_argument, "compensator: target must be %dx%d CV_8UC3", cam.width, cam.height);
  if (f.distance_mm.type() != CV_32F || f.distance_mm.size() != cam)
    return Status::error(ErrorCode::invalid_argument, "compensator: distance must be %dx%d CV_32F", cam.width, cam.height);
  if (!f.capture.empty() && (f.capture.type() != CV_8UC3 || f.capture.size() != cam))
    return Status::error(ErrorCode::invalid_argument, "compensator: capture must be %dx%d CV_8UC3", cam.width, cam.height);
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
  const float a0 = options_.initial_reflectance;
  const float a_min = options_.min_reflectance, a_max = options_.max_reflectance;
  const float ratio = options_.max_step_ratio;
  const float sat = static_cast<float>(options_.saturation_level) / 255.f;
  const float min_radiance = options_.min_radiance;
  constexpr float kInv255 = 1.f / 255.f;

  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const auto j = static_cast<std::size_t>(y) * static_cast<std::size_t>(projector_width_) + static_cast<std::size_t>(x);
      const Pixel& px = pixels_[j];
      PixelState& st = state_[j];
      std::uint8_t* o = row + 3 * x;
      if (px.camera < 0) {
        o[0] = o[1] = o[2] = 0;
        continue;
      }
      const auto c = static_cast<std::size_t>(px.camera);

      // Eq. (4), A(t) = A(t-1) C(t) / C, written against the light predicted for the
      // projection actually shown (equal to C / A(t-1) unless P was clamped).
      if (capture != nullptr && st.radiance[0] >= 0) {
        const std::uint8_t* ct = capture + 3 * c;
        bool clipped = false;
        for (int k = 0; k < 3; ++k) {
          if (st.radiance[k] < min_radiance) continue;  // unlit: A is not observable
          const float measured = ct[k] * kInv255;
          float a = measured / st.radiance[k];
          // A clipped capture only bounds A from below.
          if (measured >= sat) {
            a = std::max(a, st.a[k]);
            clipped = true;
          }
          a = std::clamp(a, st.a[k] / ratio, st.a[k] * ratio);
          st.a[k] = std::clamp(a, a_min, a_max);
        }
        stats.saturated += clipped ? 1 : 0;
        if (atlas_ != nullptr && st.key != 0) atlas_->store(st.key, st.a);
      }

      const float dt = distance[c];
      const auto key = keys != nullptr ? static_cast<std::uint32_t>(keys[c]) : 1u;
      if (!(dt > 0.f) || !(dt < 1e30f) || key == 0) {  // no surface: nothing to light
        o[0] = o[1] = o[2] = 0;
        st.radiance[0] = -1;
        st.key = 0;
        continue;
      }
      if (key != st.key) {
        const float* stored = atlas_ != nullptr ? atlas_->find(key) : nullptr;
        for (int k = 0; k < 3; ++k) st.a[k] = stored != nullptr ? stored[k] : a0;
        stats.reset += st.key != 0 ? 1 : 0;
        st.key = key;
      }
      ++stats.lit;

      // Eq. (5) (eq. (3) for the previous method: no distance term).
      const float r = dt / px.calibration_distance;
      float s_inv = proposed ? r * r : 1.f;
      if (cos_t != nullptr) s_inv *= px.calibration_cos / std::max(cos_t[c], min_cos);
      const std::uint8_t* tc = target + 3 * c;
      float q[3];
      for (int k = 0; k < 3; ++k) q[k] = tc[k] * kInv255 / st.a[k];
      float p[3];
      bool clamped = false;
      for (int k = 0; k < 3; ++k) {
        const float v = s_inv * (px.v_inv[3 * k] * q[0] + px.v_inv[3 * k + 1] * q[1] + px.v_inv[3 * k + 2] * q[2] -
                                 px.v_inv_e[k]);
        const float pc = std::clamp(v, 0.f, 1.f);
        clamped = clamped || pc != v;
        p[k] = pc;
        o[k] = static_cast<std::uint8_t>(pc * 255.f + 0.5f);
      }
      if (clamped) {
        // The light the clamped projection will give: (d / d(t))^2 V P + E.
        const PixelModel& m = models_[j];
        const float s = 1.f / s_inv;
        for (int k = 0; k < 3; ++k) {
          st.radiance[k] =
              s * (m.v[3 * k] * p[0] + m.v[3 * k + 1] * p[1] + m.v[3 * k + 2] * p[2]) + m.e[k];
        }
        ++stats.clamped;
      } else {
        for (int k = 0; k < 3; ++k) st.radiance[k] = q[k];
      }
    }
  }
  return Status::ok();
}

}  // namespace fabmark::compensation
