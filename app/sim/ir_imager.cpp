// SPDX-License-Identifier: MIT
#include "app/sim/ir_imager.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace fabmark::sim {
namespace {

constexpr std::size_t kNoiseTable = 1 << 14;
constexpr double kSourceReferenceMm = 500;  // IrSource::intensity is quoted at this distance

inline std::uint64_t splitmix64(std::uint64_t& x) noexcept {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace

NoiseSource::NoiseSource() : table_(kNoiseTable) {
  // Inverse-CDF samples at evenly spaced probabilities: an exact N(0,1) histogram
  // without any randomness in the table itself.
  for (std::size_t i = 0; i < kNoiseTable; ++i) {
    const double p = (static_cast<double>(i) + 0.5) / kNoiseTable;
    // Acklam-free inverse via erfinv by Newton on erf (the table is built once).
    double x = 0;
    for (int it = 0; it < 50; ++it) {
      const double f = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
      const double df = std::exp(-0.5 * x * x) / std::sqrt(2 * M_PI);
      x -= f / df;
    }
    table_[i] = static_cast<float>(x);
  }
}

float NoiseSource::gaussian(std::uint64_t& state) const noexcept {
  return table_[splitmix64(state) & (kNoiseTable - 1)];
}

std::uint64_t NoiseSource::next(std::uint64_t& state) noexcept { return splitmix64(state); }

std::uint64_t NoiseSource::seed_for(std::uint64_t seed, std::uint64_t stream) noexcept {
  std::uint64_t s = seed * 0x9e3779b97f4a7c15ull + stream;
  return splitmix64(s);
}

IrImager::IrImager(const rig::VirtualWorld& rig, const geometry::RigidTransform& camera_from_left)
    : rig_(rig), specular_(rig.gloss), vignetting_(static_cast<float>(rig.vignetting.ir)) {
  for (const auto& s : rig.ir_sources) {
    sources_.push_back(camera_from_left.apply(s.position_left).cast<float>());
    intensities_.push_back(static_cast<float>(s.intensity));
  }
}

void IrImager::expose(const render::SurfaceBuffer& view, const render::SurfaceRenderer& renderer, bool strobe_lit,
                      std::uint64_t seed, cv::Mat& out, MotionBlur* motion) {
  const int w = view.width, h = view.height;
  const auto ambient = static_cast<float>(rig_.ir_ambient);
  const auto background = static_cast<float>(rig_.ir_background);
  const auto gain = static_cast<float>(rig_.ir_exposure_gain);
  const auto ref2 = static_cast<float>(kSourceReferenceMm * kSourceReferenceMm);
  const double sigma = rig_.ir_sensor.blur_sigma_px;
  // Outside the object's region the scene is the flat background, which blur
  // leaves unchanged: light and blur only the region plus the kernel's reach.
  // The motion smears the object up to half its travel beyond where it is mid-exposure.
  const int margin = static_cast<int>(std::ceil(4 * sigma)) + 1 + (motion != nullptr ? motion->reach_px() : 0);
  const cv::Rect region = cv::Rect(view.roi_x0 - margin, view.roi_y0 - margin, view.roi_x1 - view.roi_x0 + 2 * margin,
                                   view.roi_y1 - view.roi_y0 + 2 * margin) &
                          cv::Rect(0, 0, w, h);
  irradiance_.create(h, w, CV_32F);
  irradiance_.setTo(background);
  for (int y = region.y; y < region.y + region.height; ++y) {
    auto* row = irradiance_.ptr<float>(y);
    for (int x = region.x; x < region.x + region.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      if (!view.seen(i)) continue;  // the object or the occluder
      float e = ambient, gloss = 0;
      if (strobe_lit) {
        const Eigen::Vector3f& ray = renderer.ray(i);
        const Eigen::Vector3f p = view.distance[i] * ray;
        const Eigen::Vector3f& n = view.normal_cam[i];
        for (std::size_t k = 0; k < sources_.size(); ++k) {
          const Eigen::Vector3f l = sources_[k] - p;
          const float r2 = l.squaredNorm();
          const float inv_r = 1.f / std::sqrt(r2);
          const float cos_in = n.dot(l) * inv_r;
          if (!(cos_in > 0)) continue;
          const float irradiance = intensities_[k] * cos_in * ref2 / r2;
          e += irradiance;
          if (specular_.on()) {
            // Half-vector between the unit directions to the source and to the camera (-ray).
            const Eigen::Vector3f h = l * inv_r - ray;
            gloss += irradiance * specular_(n.dot(h) / h.norm());
          }
        }
      }
      // The lobe is white: the ink's albedo does not dim it.
      row[x] = gain * (view.albedo_ir[i] * e + gloss);
    }
  }
  if (motion != nullptr) motion->apply(irradiance_, region);
  if (sigma > 0 && region.area() > 0) {
    // BORDER_ISOLATED: the region's border is the flat background, replicated.
    cv::GaussianBlur(irradiance_(region), blurred_, cv::Size(0, 0), sigma, sigma,
                     cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
    blurred_.copyTo(irradiance_(region));
  }
  const int levels = (1 << rig_.ir_sensor.bits) - 1;
  const auto full = static_cast<float>(levels);
  const auto read = static_cast<float>(rig_.ir_sensor.read_noise);
  const auto shot = static_cast<float>(rig_.ir_sensor.shot_noise);
  // Noise SD by signal level, looked up instead of a square root per pixel.
  sd_by_level_.resize(static_cast<std::size_t>(levels) + 1);
  for (int v = 0; v <= levels; ++v) {
    sd_by_level_[static_cast<std::size_t>(v)] = std::sqrt(read * read + shot * shot * static_cast<float>(v));
  }
  const bool eight = rig_.ir_sensor.bits == 8;
  out.create(h, w, eight ? CV_8UC1 : CV_16UC1);
  const float* table = noise_.table();
  const bool vignetted = vignetting_ != 0;
  const auto n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (vignetted && lens_.size() != n) {
    // Once per camera (its rays do not change): the cos^4 law from each unit ray's z.
    lens_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      lens_[i] = static_cast<float>(rig::Vignetting::factor(renderer.ray(i).z(), vignetting_));
  }
  for (int y = 0; y < h; ++y) {
    const auto* src = irradiance_.ptr<float>(y);
    const std::size_t row0 = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    std::uint64_t state = NoiseSource::seed_for(seed, static_cast<std::uint64_t>(y));
    std::uint64_t bits = 0;
    for (int x = 0; x < w; ++x) {
      // One 64-bit draw gives four 14-bit table indices.
      if ((x & 3) == 0) bits = NoiseSource::next(state);
      const float g = table[bits & (NoiseSource::kTableSize - 1)];
      bits >>= 16;
      const float lens = vignetted ? lens_[row0 + static_cast<std::size_t>(x)] : 1.f;
      const float v = std::clamp(src[x] * lens * full, 0.0f, full);
      const float noisy = v + sd_by_level_[static_cast<std::size_t>(v)] * g;
      const int q = std::clamp(static_cast<int>(noisy + 0.5f), 0, levels);  // noisy + 0.5 < 0 clamps to 0 too
      if (eight) {
        out.ptr<std::uint8_t>(y)[x] = static_cast<std::uint8_t>(q);
      } else {
        out.ptr<std::uint16_t>(y)[x] = static_cast<std::uint16_t>(q);
      }
    }
  }
}

}  // namespace fabmark::sim
