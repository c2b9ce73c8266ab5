// SPDX-License-Identifier: MIT
#include "app/sim/rgb_capture.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fabmark::sim {
namespace {

std::vector<float> gaussian_kernel(double sigma) {
  if (!(sigma > 0)) return {1.f};
  const int radius = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
  std::vector<float> k(static_cast<std::size_t>(2 * radius + 1));
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) {
    const double v = std::exp(-0.5 * i * i / (sigma * sigma));
    k[static_cast<std::size_t>(i + radius)] = static_cast<float>(v);
    sum += v;
  }
  for (auto& v : k) v = static_cast<float>(v / sum);
  return k;
}

}  // namespace

Result<RgbCapture> RgbCapture::create(const rig::VirtualWorld& rig, std::uint64_t seed) {
  const auto& cam = rig.rgb;
  const auto& proj = rig.projector;
  if (cam.width <= 0 || cam.height <= 0 || proj.width <= 0 || proj.height <= 0) {
    return Status::error(ErrorCode::invalid_argument, "rgb capture: camera %dx%d, projector %dx%d", cam.width,
                         cam.height, proj.width, proj.height);
  }
  if (!(rig.radiometry.reference_distance_mm > 0)) {
    return Status::error(ErrorCode::invalid_argument, "rgb capture: reference distance %g mm",
                         rig.radiometry.reference_distance_mm);
  }
  RgbCapture c;
  c.radiometry_ = rig.radiometry;
  c.sensor_ = rig.rgb_sensor;
  c.camera_width_ = cam.width;
  c.camera_height_ = cam.height;
  c.projector_width_ = proj.width;
  c.projector_height_ = proj.height;
  const auto n = static_cast<std::size_t>(cam.width) * static_cast<std::size_t>(cam.height);
  c.map_x_.assign(n, -2.f);
  c.map_y_.assign(n, -2.f);
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const auto ray = cam.ray(Eigen::Vector2d(x, y));
      if (!ray) continue;
      const auto p = proj.project(*ray);  // same centre and axes: the ray is the projector's too
      if (!p || !proj.contains(*p)) continue;
      const auto i = static_cast<std::size_t>(y) * static_cast<std::size_t>(cam.width) + static_cast<std::size_t>(x);
      c.map_x_[i] = static_cast<float>(p->x());
      c.map_y_[i] = static_cast<float>(p->y());
    }
  }
  // The projector's response (virtual_world.hpp): light emitted per byte.
  c.response_.resize(256);
  for (int v = 0; v < 256; ++v) {
    const double b = rig.radiometry.projector_black;
    c.response_[static_cast<std::size_t>(v)] =
        static_cast<float>(b + (1 - b) * std::pow(v / 255.0, rig.radiometry.projector_gamma));
  }
  c.projector_kernel_ = gaussian_kernel(rig.radiometry.projector_psf_sigma_px);
  c.camera_kernel_ = gaussian_kernel(rig.rgb_sensor.blur_sigma_px);
  c.projected_.assign(3 * static_cast<std::size_t>(proj.width) * static_cast<std::size_t>(proj.height), 0.f);
  c.irradiance_.assign(3 * n, 0.f);
  c.scratch_.assign(3 * std::max(n, static_cast<std::size_t>(proj.width) * static_cast<std::size_t>(proj.height)), 0.f);
  c.noise_state_ = NoiseSource::seed_for(seed, 0x5267625f);  // "Rgb_": a stream of its own
  return c;
}

void RgbCapture::blur(std::vector<float>& image, int w, int h, const std::vector<float>& kernel) noexcept {
  if (kernel.size() < 3) return;
  // Separable Gaussian, edges clamped (BORDER_REPLICATE), over headers on our buffers.
  const cv::Mat k(static_cast<int>(kernel.size()), 1, CV_32F, const_cast<float*>(kernel.data()));
  cv::Mat src(h, w, CV_32FC3, image.data()), dst(h, w, CV_32FC3, scratch_.data());
  cv::sepFilter2D(src, dst, CV_32F, k, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  dst.copyTo(src);
}

Status RgbCapture::capture(const render::SurfaceBuffer& surface, const Eigen::Vector3f& base_colour,
                           const cv::Mat& projector_rgb, cv::Mat& out, RgbCaptureStats& stats) {
  if (surface.width != camera_width_ || surface.height != camera_height_) {
    return Status::error(ErrorCode::invalid_argument, "rgb capture: surface buffer %dx%d; camera is %dx%d",
                         surface.width, surface.height, camera_width_, camera_height_);
  }
  if (projector_rgb.type() != CV_8UC3 || projector_rgb.cols != projector_width_ ||
      projector_rgb.rows != projector_height_) {
    return Status::error(ErrorCode::invalid_argument, "rgb capture: projector frame must be %dx%d CV_8UC3",
                         projector_width_, projector_height_);
  }
  if (out.type() != CV_8UC3 || out.cols != camera_width_ || out.rows != camera_height_) {
    return Status::error(ErrorCode::invalid_argument, "rgb capture: output must be %dx%d CV_8UC3", camera_width_,
                         camera_height_);
  }
  stats = RgbCaptureStats{};
  for (int y = 0; y < projector_height_; ++y) {
    const auto* row = projector_rgb.ptr<std::uint8_t>(y);
    float* dst = &projected_[3 * static_cast<std::size_t>(y) * static_cast<std::size_t>(projector_width_)];
    for (int x = 0; x < 3 * projector_width_; ++x) dst[x] = response_[row[x]];
  }
  blur(projected_, projector_width_, projector_height_, projector_kernel_);

  const Eigen::Matrix3f V = radiometry_.V.cast<float>();
  const Eigen::Vector3f E = radiometry_.E.cast<float>();
  const auto d_ref = static_cast<float>(radiometry_.reference_distance_mm);
  const std::size_t n = static_cast<std::size_t>(camera_width_) * static_cast<std::size_t>(camera_height_);
  for (std::size_t i = 0; i < n; ++i) {
    float* c = &irradiance_[3 * i];
    if (!surface.covered(i)) {
      c[0] = c[1] = c[2] = 0.f;
      continue;
    }
    ++stats.surface_pixels;
    Eigen::Vector3f p = Eigen::Vector3f::Zero();
    const float u = map_x_[i], v = map_y_[i];
    if (u > -1.f) {
      // Bilinear: the projector pixel grid is not the camera's.
      const float fu = std::clamp(u, 0.f, static_cast<float>(projector_width_ - 1));
      const float fv = std::clamp(v, 0.f, static_cast<float>(projector_height_ - 1));
      const int x0 = std::min(static_cast<int>(fu), projector_width_ - 2);
      const int y0 = std::min(static_cast<int>(fv), projector_height_ - 2);
      const float wx = fu - static_cast<float>(x0), wy = fv - static_cast<float>(y0);
      const auto at = [&](int xx, int yy) {
        const float* q = &projected_[3 * (static_cast<std::size_t>(yy) * static_cast<std::size_t>(projector_width_) +
                                          static_cast<std::size_t>(xx))];
        return Eigen::Vector3f(q[0], q[1], q[2]);
      };
      p = (at(x0, y0) * (1 - wx) + at(x0 + 1, y0) * wx) * (1 - wy) +
          (at(x0, y0 + 1) * (1 - wx) + at(x0 + 1, y0 + 1) * wx) * wy;
    }
    const float dt = std::max(surface.distance[i], 1e-3f);
    const float falloff = (d_ref / dt) * (d_ref / dt) * std::max(surface.cos_incidence[i], 0.f);
    const Eigen::Vector3f light = falloff * (V * p) + E;
    const Eigen::Vector3f a = surface.albedo_visible[i] * base_colour;
    for (int ch = 0; ch < 3; ++ch) c[ch] = a[ch] * light[ch];
  }
  blur(irradiance_, camera_width_, camera_height_, camera_kernel_);

  const float full = static_cast<float>((1 << sensor_.bits) - 1);
  const float to8 = 255.f / full;
  const auto read = static_cast<float>(sensor_.read_noise), shot = static_cast<float>(sensor_.shot_noise);
  for (int y = 0; y < camera_height_; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < camera_width_; ++x) {
      const std::size_t i =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(camera_width_) + static_cast<std::size_t>(x);
      const float* c = &irradiance_[3 * i];
      bool clipped = false;
      for (int ch = 0; ch < 3; ++ch) {
        float level = c[ch] * full;
        clipped = clipped || level > full;
        if (noise_)
          level += noise_table_.gaussian(noise_state_) * std::sqrt(read * read + shot * shot * std::max(level, 0.f));
        row[3 * x + ch] = static_cast<std::uint8_t>(std::clamp(level * to8 + 0.5f, 0.f, 255.f));
      }
      stats.clipped_pixels += clipped ? 1 : 0;
    }
  }
  return Status::ok();
}

}  // namespace fabmark::sim
