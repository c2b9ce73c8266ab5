// SPDX-License-Identifier: MIT
#include "app/sim/rgb_capture.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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
  c.camera_vignette_.assign(n, 1.f);
  c.projector_vignette_.assign(n, 1.f);
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const auto ray = cam.ray(Eigen::Vector2d(x, y));
      if (!ray) continue;
      // Vignetting of both lenses from the one ray they share (cos theta = its z).
      const double cos_theta = ray->normalized().z();
      const auto k = static_cast<std::size_t>(y) * static_cast<std::size_t>(cam.width) + static_cast<std::size_t>(x);
      c.camera_vignette_[k] = static_cast<float>(rig::Vignetting::factor(cos_theta, rig.vignetting.rgb));
      c.projector_vignette_[k] = static_cast<float>(rig::Vignetting::factor(cos_theta, rig.vignetting.projector));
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
  DefocusLens lens;
  lens.psf_sigma_px = rig.radiometry.projector_psf_sigma_px;
  lens.aperture_mm = rig.radiometry.projector_aperture_mm;
  lens.focus_mm =
      rig.radiometry.projector_focus_mm > 0 ? rig.radiometry.projector_focus_mm : rig.radiometry.reference_distance_mm;
  lens.focal_px = proj.fx;
  c.defocus_ = ProjectorDefocus(lens, proj.width, proj.height);
  c.specular_ = SpecularTable(rig.gloss);
  c.ink_ = rig.print.ink_density_rgb.cast<float>();
  // The room's up is IR-left's image up (-y), the usual level mounting; E holds
  // for the normal n_0 = -z facing this camera.
  c.up_ = (rig.rgb_from_left.R * Eigen::Vector3d(0, -1, 0)).normalized().cast<float>();
  c.sky_fraction_ = static_cast<float>(rig.radiometry.ambient_sky_fraction);
  c.sky_norm_ = std::max(1.f - c.up_.z(), 1e-3f);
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
  return capture(surface, base_colour, projector_rgb, cv::Mat(), 1.f, out, stats);
}

Status RgbCapture::capture(const render::SurfaceBuffer& surface, const Eigen::Vector3f& base_colour,
                           const cv::Mat& projector_rgb, const cv::Mat& second, float first_share, cv::Mat& out,
                           RgbCaptureStats& stats, MotionBlur* motion) {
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
  if (!second.empty() && (second.type() != CV_8UC3 || second.cols != projector_width_ ||
                          second.rows != projector_height_ || !(first_share >= 0.f && first_share <= 1.f))) {
    return Status::error(ErrorCode::invalid_argument,
                         "rgb capture: the second projector frame must be %dx%d CV_8UC3, with a share in [0, 1]",
                         projector_width_, projector_height_);
  }
  stats = RgbCaptureStats{};
  for (int y = 0; y < projector_height_; ++y) {
    const auto* row = projector_rgb.ptr<std::uint8_t>(y);
    float* dst = &projected_[3 * static_cast<std::size_t>(y) * static_cast<std::size_t>(projector_width_)];
    if (second.empty()) {
      for (int x = 0; x < 3 * projector_width_; ++x) dst[x] = response_[row[x]];
    } else {
      const auto* row2 = second.ptr<std::uint8_t>(y);
      const float s0 = first_share, s1 = 1.f - first_share;
      for (int x = 0; x < 3 * projector_width_; ++x) dst[x] = s0 * response_[row[x]] + s1 * response_[row2[x]];
    }
  }
  if (defocus_.enabled()) {
    // The depths in view and the projector rectangle they are lit from.
    float near = std::numeric_limits<float>::infinity(), far = 0;
    float u0 = std::numeric_limits<float>::infinity(), v0 = u0, u1 = -1, v1 = -1;
    // A buffer made by hand may leave its ROI empty: then the whole image.
    const bool roi = surface.roi_x1 > surface.roi_x0 && surface.roi_y1 > surface.roi_y0;
    const int x0 = roi ? surface.roi_x0 : 0, x1 = roi ? surface.roi_x1 : camera_width_;
    const int y0 = roi ? surface.roi_y0 : 0, y1 = roi ? surface.roi_y1 : camera_height_;
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const std::size_t i =
            static_cast<std::size_t>(y) * static_cast<std::size_t>(camera_width_) + static_cast<std::size_t>(x);
        if (!surface.seen(i) || !(map_x_[i] > -1.f)) continue;
        near = std::min(near, surface.depth[i]);
        far = std::max(far, surface.depth[i]);
        u0 = std::min(u0, map_x_[i]);
        u1 = std::max(u1, map_x_[i]);
        v0 = std::min(v0, map_y_[i]);
        v1 = std::max(v1, map_y_[i]);
      }
    }
    if (far > 0) {
      const cv::Rect reach(static_cast<int>(std::floor(u0)) - 1, static_cast<int>(std::floor(v0)) - 1,
                           static_cast<int>(std::ceil(u1 - u0)) + 3, static_cast<int>(std::ceil(v1 - v0)) + 3);
      const cv::Mat projected(projector_height_, projector_width_, CV_32FC3, projected_.data());
      defocus_.prepare(projected, near, far, reach);
    }
  } else {
    blur(projected_, projector_width_, projector_height_, projector_kernel_);
  }

  const Eigen::Matrix3f V = radiometry_.V.cast<float>();
  const Eigen::Vector3f E = radiometry_.E.cast<float>();
  const auto d_ref = static_cast<float>(radiometry_.reference_distance_mm);
  const std::size_t n = static_cast<std::size_t>(camera_width_) * static_cast<std::size_t>(camera_height_);
  for (std::size_t i = 0; i < n; ++i) {
    float* c = &irradiance_[3 * i];
    if (!surface.seen(i)) {
      c[0] = c[1] = c[2] = 0.f;
      continue;
    }
    const bool skin = surface.triangle[i] == render::kOccluderTriangle;
    stats.surface_pixels += skin ? 0 : 1;
    Eigen::Vector3f p = Eigen::Vector3f::Zero();
    const float u = map_x_[i], v = map_y_[i];
    if (u > -1.f && defocus_.enabled()) {
      p = defocus_.sample(u, v, surface.depth[i]);
    } else if (u > -1.f) {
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
    p *= projector_vignette_[i];
    const float dt = std::max(surface.distance[i], 1e-3f);
    const float cos_in = std::max(surface.cos_incidence[i], 0.f);
    const float inverse_square = (d_ref / dt) * (d_ref / dt);
    const Eigen::Vector3f vp = V * p;
    // Room light from the ceiling's hemisphere, relative to a surface facing us.
    const float sky = 1.f - sky_fraction_ + sky_fraction_ * (1.f + surface.normal_cam[i].dot(up_)) / sky_norm_;
    const Eigen::Vector3f light = inverse_square * cos_in * vp + sky * E;
    // Coaxial light: the half-vector is the viewing ray, so n.h = cos(theta).
    // (The print's; skin's own sheen is left out.)
    const float gloss = specular_.on() && !skin ? inverse_square * specular_(cos_in) * cos_in : 0.f;
    const float albedo = surface.albedo_visible[i];
    const float vignette = camera_vignette_[i];
    for (int ch = 0; ch < 3; ++ch) {
      const float printed = 1.f - ink_[ch] * (1.f - albedo);  // the printer's ink colour (print_model.hpp)
      const float reflectance = skin ? occluder_colour_[ch] : printed * base_colour[ch];
      c[ch] = vignette * (reflectance * light[ch] + gloss * vp[ch]);
    }
  }
  if (motion != nullptr && motion->extent_px() > 0.f) {
    // The light a pixel gathers over the exposure, as the object slides under it;
    // the silhouette smears outward, so the region grows by the blur's reach.
    const bool roi = surface.roi_x1 > surface.roi_x0 && surface.roi_y1 > surface.roi_y0;
    const cv::Rect seen =
        roi ? cv::Rect(surface.roi_x0, surface.roi_y0, surface.roi_x1 - surface.roi_x0, surface.roi_y1 - surface.roi_y0)
            : cv::Rect(0, 0, camera_width_, camera_height_);
    cv::Mat image(camera_height_, camera_width_, CV_32FC3, irradiance_.data());
    motion->apply(image, motion->reach(seen, camera_width_, camera_height_));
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
