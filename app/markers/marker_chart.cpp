// SPDX-License-Identifier: MIT
#include "app/markers/marker_chart.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace fabmark::markers {

void render_marker_chart(const geometry::PinholeCamera& camera, std::span<const MarkerPlacement> markers,
                         const MarkerTexture& texture, const ChartLighting& lighting, cv::Mat& out) {
  const int w = camera.width, h = camera.height;
  cv::Mat reflectance(h, w, CV_32F, cv::Scalar(1.0));
  const int ss = std::max(1, lighting.supersample);
  for (const auto& m : markers) {
    if (m.centre.z() <= 0 || m.normal.dot(m.centre) >= 0) continue;  // behind or facing away
    const Eigen::Vector3d bt = m.bitangent();
    const double half = MarkerTexture::kExtent * m.size;
    // Image bounding box of the texture square.
    double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
    bool visible = true;
    for (const double sa : {-1.0, 1.0}) {
      for (const double sb : {-1.0, 1.0}) {
        const auto p = camera.project(m.centre + half * (sa * m.tangent + sb * bt));
        if (!p) {
          visible = false;
          break;
        }
        u0 = std::min(u0, p->x()), u1 = std::max(u1, p->x());
        v0 = std::min(v0, p->y()), v1 = std::max(v1, p->y());
      }
    }
    if (!visible) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(u0)) - 1);
    const int x1 = std::min(w - 1, static_cast<int>(std::ceil(u1)) + 1);
    const int y0 = std::max(0, static_cast<int>(std::floor(v0)) - 1);
    const int y1 = std::min(h - 1, static_cast<int>(std::ceil(v1)) + 1);
    const double nc = m.normal.dot(m.centre);
    for (int y = y0; y <= y1; ++y) {
      auto* row = reflectance.ptr<float>(y);
      for (int x = x0; x <= x1; ++x) {
        double sum = 0;
        for (int sy = 0; sy < ss; ++sy) {
          for (int sx = 0; sx < ss; ++sx) {
            const Eigen::Vector2d px(x - 0.5 + (sx + 0.5) / ss, y - 0.5 + (sy + 0.5) / ss);
            const auto ray = camera.ray(px);
            if (!ray) {
              sum += 1;
              continue;
            }
            const double denom = m.normal.dot(*ray);
            if (std::abs(denom) < 1e-9) {
              sum += 1;
              continue;
            }
            const Eigen::Vector3d d = (nc / denom) * *ray - m.centre;
            sum += texture.sample(d.dot(m.tangent) / m.size, d.dot(bt) / m.size);
          }
        }
        const double r = sum / (ss * ss);
        row[x] = std::min(row[x], static_cast<float>(1.0 - lighting.contrast * (1.0 - r)));
      }
    }
  }
  cv::Mat radiance(h, w, CV_32F);
  for (int y = 0; y < h; ++y) {
    const auto* rr = reflectance.ptr<float>(y);
    auto* out_row = radiance.ptr<float>(y);
    const double fy = (y - 0.5 * h) / (0.5 * h);
    for (int x = 0; x < w; ++x) {
      const double fx = (x - 0.5 * w) / (0.5 * w);
      const double light = lighting.level * (1.0 - lighting.gradient * 0.5 * (fx + 1.0) + 0.5 * lighting.gradient) *
                           (1.0 - lighting.vignetting * 0.5 * (fx * fx + fy * fy));
      out_row[x] = static_cast<float>(light * rr[x]);
    }
  }
  if (lighting.blur_sigma_px > 0) cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), lighting.blur_sigma_px);
  if (lighting.noise_sd > 0) {
    cv::Mat noise(h, w, CV_32F);
    cv::RNG rng(lighting.seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, lighting.noise_sd);
    radiance += noise;
  }
  radiance.convertTo(out, CV_8U);  // rounds and saturates
}

void render_layout_chart(const geometry::PinholeCamera& camera, const geometry::RigidTransform& camera_from_model,
                         const MarkerLayout& layout, const MarkerTexture& texture, const ChartLighting& lighting,
                         cv::Mat& out) {
  std::vector<MarkerPlacement> placed;
  placed.reserve(layout.markers.size());
  for (const auto& m : layout.markers) {
    MarkerPlacement p = m;
    p.centre = camera_from_model.apply(m.centre);
    p.normal = camera_from_model.R * m.normal;
    p.tangent = camera_from_model.R * m.tangent;
    placed.push_back(p);
  }
  render_marker_chart(camera, placed, texture, lighting, out);
}

}  // namespace fabmark::markers
