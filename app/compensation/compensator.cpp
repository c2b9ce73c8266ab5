// SPDX-License-Identifier: MIT
#include "app/compensation/compensator.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace fabmark::compensation {

namespace {
// Added to A's estimate and to the A held before their ratio is taken for the
// occlusion test: a reflectance step of 0.02 (5 levels on white) in a dark or
// barely lit channel cannot spread the three ratios (CompensatorOptions::occlusion_spread).
constexpr float kOcclusionFloor = 0.02f;
}  // namespace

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
  if (static_cast<long>(map.camera_width) * map.camera_height < 2) {
    return Status::error(ErrorCode::invalid_argument, "compensator: a %dx%d camera (at least two pixels)",
                         map.camera_width, map.camera_height);
  }
  Compensator c;
  c.options_ = options;
  c.projector_width_ = map.projector_width;
  c.projector_height_ = map.projector_height;
  c.camera_width_ = map.camera_width;
  c.camera_height_ = map.camera_height;
  c.plane_distance_ = static_cast<float>(mixing.plane_distance_mm);
  c.path_ = kernel::best_path();
  const auto np = map.camera_of_projector.size();
  const auto usable = [&](std::size_t j) {
    const std::int32_t cam = map.camera_of_projector[j];
    return cam >= 0 && mixing.valid[static_cast<std::size_t>(cam)] != 0;
  };
  // Compact numbering and the runs of each row.
  c.compact_of_projector_.assign(np, -1);
  c.row_runs_.assign(static_cast<std::size_t>(c.projector_height_) + 1, 0);
  for (int y = 0; y < c.projector_height_; ++y) {
    c.row_runs_[static_cast<std::size_t>(y)] = c.runs_.size();
    for (int x = 0; x < c.projector_width_; ++x) {
      const auto j =
          static_cast<std::size_t>(y) * static_cast<std::size_t>(c.projector_width_) + static_cast<std::size_t>(x);
      if (!usable(j)) continue;
      if (c.runs_.empty() || c.row_runs_[static_cast<std::size_t>(y)] == c.runs_.size() || c.runs_.back().x1 != x)
        c.runs_.push_back(Run{x, x, c.camera_.size()});
      ++c.runs_.back().x1;
      c.compact_of_projector_[j] = static_cast<std::int32_t>(c.camera_.size());
      c.camera_.push_back(map.camera_of_projector[j]);
    }
  }
  c.row_runs_.back() = c.runs_.size();
  const std::size_t n = c.camera_.size();
  constexpr auto kLanes = static_cast<std::size_t>(kernel::kLanes);
  c.model_.assign((n + kLanes - 1) / kLanes, kernel::ModelBlock{});
  c.state_.assign(c.model_.size(), kernel::StateBlock{});
  c.lit_.assign(static_cast<std::size_t>(c.projector_height_), Span{});
  if (options.occlusion_spread > 0) {
    c.masked_until_.assign(static_cast<std::size_t>(c.projector_width_) * static_cast<std::size_t>(c.projector_height_),
                           0);
    c.masked_.assign(n, 0);  // only pixels with a camera pixel are ever masked
  }

  // One fixed-point scale for every pixel: the largest entry of V^-1 and V^-1 E
  // maps to 30000 of int16's 32767.
  float largest = 1e-6f;
  std::vector<Eigen::Matrix3f> inverses(n);
  for (std::size_t p = 0; p < n; ++p) {
    const auto ci = static_cast<std::size_t>(c.camera_[p]);
    inverses[p] = mixing.V[ci].inverse();
    largest =
        std::max({largest, inverses[p].cwiseAbs().maxCoeff(), (inverses[p] * mixing.E[ci]).cwiseAbs().maxCoeff()});
  }
  c.matrix_scale_ = 30000.f / largest;
  const auto fix = [&](float v) { return static_cast<std::int16_t>(std::lround(v * c.matrix_scale_)); };
  for (std::size_t p = 0; p < n; ++p) {
    const auto ci = static_cast<std::size_t>(c.camera_[p]);
    const Eigen::Vector3f v_inv_e = inverses[p] * mixing.E[ci];
    kernel::ModelBlock& m = c.model_[p / kLanes];
    const std::size_t l = p % kLanes;
    m.inv_distance[l] = 1.f / mixing.distance_mm[ci];
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) {
        m.v_inv[3 * r + k][l] = fix(inverses[p](r, k));
      }
      m.v_inv_e[r][l] = fix(v_inv_e[r]);
    }
  }
  c.reset();
  return c;
}

float Compensator::fixed_initial_reflectance() const noexcept {
  // Inside the bounds every other A obeys, so 1 / A(0) is finite.
  const float a_min = std::max(1.f, options_.min_reflectance * kernel::kFixed);
  const float a_max = std::min(65534.f, options_.max_reflectance * kernel::kFixed);
  return std::clamp(std::round(options_.initial_reflectance * kernel::kFixed), a_min, a_max);
}

void Compensator::reset() noexcept {
  const auto a0 = static_cast<std::uint16_t>(fixed_initial_reflectance());
  for (auto& s : state_) {
    s = kernel::StateBlock{};
    for (auto& channel : s.a) std::fill(std::begin(channel), std::end(channel), a0);
  }
  std::fill(lit_.begin(), lit_.end(), Span{});
  std::fill(masked_until_.begin(), masked_until_.end(), 0);
  masked_count_ = 0;
}

void Compensator::mask(std::size_t projector_index) noexcept {
  std::uint32_t& until = masked_until_[projector_index];
  if (until <= step_count_) {                     // not listed yet
    if (masked_count_ == masked_.size()) return;  // every calibrated pixel is listed: cannot happen
    masked_[masked_count_++] = static_cast<std::int32_t>(projector_index);
  }
  until = static_cast<std::uint32_t>(step_count_) + static_cast<std::uint32_t>(options_.occlusion_hold_steps);
}

void Compensator::apply_masks(cv::Mat& out) noexcept {
  for (std::size_t i = 0; i < masked_count_;) {
    const auto j = static_cast<std::size_t>(masked_[i]);
    if (masked_until_[j] <= step_count_) {  // expired: off the list (the last takes its place)
      masked_until_[j] = 0;
      masked_[i] = masked_[--masked_count_];
      continue;
    }
    const auto w = static_cast<std::size_t>(projector_width_);
    std::memset(out.ptr<std::uint8_t>(static_cast<int>(j / w)) + 3 * (j % w), 0, 3);
    ++i;
  }
}

Eigen::Vector3f Compensator::reflectance(int projector_index) const noexcept {
  const std::int32_t p = compact_of_projector_[static_cast<std::size_t>(projector_index)];
  if (p < 0) return Eigen::Vector3f::Constant(fixed_initial_reflectance() / kernel::kFixed);
  const auto& s = state_[static_cast<std::size_t>(p) / kernel::kLanes];
  const auto l = static_cast<std::size_t>(p) % kernel::kLanes;
  return Eigen::Vector3f(s.a[0][l], s.a[1][l], s.a[2][l]) / kernel::kFixed;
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
  if (!f.reflectance_prior.empty() && (f.reflectance_prior.type() != CV_32F || f.reflectance_prior.size() != cam ||
                                       !f.reflectance_prior.isContinuous()))
    return Status::error(ErrorCode::invalid_argument, "compensator: the reflectance prior must be %dx%d CV_32F",
                         cam.width, cam.height);
  if (!f.rows.empty() && f.rows.size() != static_cast<std::size_t>(projector_height_))
    return Status::error(ErrorCode::invalid_argument, "compensator: %zu row spans for a projector %d rows high",
                         f.rows.size(), projector_height_);
  if (out.type() != CV_8UC3 || out.cols != projector_width_ || out.rows != projector_height_)
    return Status::error(ErrorCode::invalid_argument, "compensator: projector frame must be %dx%d CV_8UC3",
                         projector_width_, projector_height_);
  if (!f.target.isContinuous() || !f.distance_mm.isContinuous() || (!f.capture.empty() && !f.capture.isContinuous()) ||
      (!f.surface_key.empty() && !f.surface_key.isContinuous()))
    return Status::error(ErrorCode::invalid_argument, "compensator: camera-sized inputs must be continuous");
  return Status::ok();
}

namespace {

// Black over columns [x0, x1) of a projector row (nothing if the range is empty).
void black(std::uint8_t* row, int x0, int x1) noexcept {
  if (x1 > x0) std::memset(row + 3 * x0, 0, 3 * static_cast<std::size_t>(x1 - x0));
}

}  // namespace

void Compensator::gather(const CompensationFrame& f, std::size_t first, int count, kernel::Tile& t) const noexcept {
  const std::int32_t* cam = camera_.data() + first;
  const auto last = static_cast<std::size_t>(camera_width_) * static_cast<std::size_t>(camera_height_) - 1;
  // One word per pixel: the 4 bytes from the pixel's first; at the image's last
  // pixel, whose fourth byte would lie past the buffer, the 4 ending with its last,
  // shifted down. Constant-size loads, no branch.
  const auto rgb = [last](const std::uint8_t* image, std::size_t c) {
    const std::size_t at_end = c == last ? 1 : 0;
    std::uint32_t w;
    std::memcpy(&w, image + 3 * c - at_end, 4);
    return w >> (8 * at_end);
  };
  const auto* target = f.target.ptr<std::uint8_t>();
  const auto* distance = f.distance_mm.ptr<float>();
  const auto* keys = f.surface_key.empty() ? nullptr : f.surface_key.ptr<std::int32_t>();
  const auto* capture = f.capture.empty() ? nullptr : f.capture.ptr<std::uint8_t>();
  // One pass over the camera pixels for every plane a step reads, the optional
  // planes chosen once per tile: the camera index is loaded once per pixel.
  const auto pass = [&](auto with_keys, auto with_capture) {
    for (int i = 0; i < count; ++i) {
      const auto c = static_cast<std::size_t>(cam[i]);
      t.distance[i] = distance[c];
      t.target[i] = rgb(target, c);
      if constexpr (with_keys) {
        t.key[i] = static_cast<std::uint32_t>(keys[c]);
      } else {
        t.key[i] = 1u;  // the surface never changes
      }
      if constexpr (with_capture) t.capture[i] = rgb(capture, c);
    }
  };
  using yes = std::true_type;
  using no = std::false_type;
  if (keys != nullptr) {
    capture != nullptr ? pass(yes{}, yes{}) : pass(yes{}, no{});
  } else {
    capture != nullptr ? pass(no{}, yes{}) : pass(no{}, no{});
  }
  if (options_.foreshortening && options_.method == Method::proposed) {
    const auto* cos_t = f.cos_incidence.ptr<float>();
    for (int i = 0; i < count; ++i) t.cos_incidence[i] = cos_t[cam[i]];
  }
  if (!f.reflectance_prior.empty()) {
    // Not a number: no prior (1); negative: black ink (A(0) then sits at the bound).
    const auto* prior = f.reflectance_prior.ptr<float>();
    for (int i = 0; i < count; ++i) {
      const float p = prior[cam[i]];
      t.prior[i] = p == p ? std::clamp(p, 0.f, 16.f) : 1.f;
    }
  }
}

// The hull of row y's surface pixels in columns [x0, x1): scanned in from both
// ends, so the pixels read are those off the surface at the row's two ends.
Compensator::Span Compensator::surface_span(const CompensationFrame& f, int y, int x0, int x1) const noexcept {
  const auto* distance = f.distance_mm.ptr<float>();
  const auto* keys = f.surface_key.empty() ? nullptr : f.surface_key.ptr<std::int32_t>();
  const auto on_surface = [&](const Run& run, int x) {
    const auto c = static_cast<std::size_t>(camera_[run.first + static_cast<std::size_t>(x - run.x0)]);
    return kernel::has_surface(distance[c], keys != nullptr ? static_cast<std::uint32_t>(keys[c]) : 1u);
  };
  const std::size_t r0 = row_runs_[static_cast<std::size_t>(y)], r1 = row_runs_[static_cast<std::size_t>(y) + 1];
  Span span{x1, x0};
  for (std::size_t r = r0; r < r1 && span.empty(); ++r) {
    const Run& run = runs_[r];
    for (int x = std::max(run.x0, x0); x < std::min(run.x1, x1); ++x) {
      if (on_surface(run, x)) {
        span.x0 = x;
        break;
      }
    }
  }
  if (span.x0 >= x1) return Span{};
  for (std::size_t r = r1; r > r0; --r) {
    const Run& run = runs_[r - 1];
    for (int x = std::min(run.x1, x1) - 1; x >= std::max(run.x0, x0); --x) {
      if (on_surface(run, x)) {
        span.x1 = x + 1;
        return span;
      }
    }
  }
  return span;  // not reached: the left scan found a surface pixel
}

// Columns [x0, x1) of row y are not computed this step although the last one may
// have lit them: they are marked unlit, so a later step does not learn A from a
// capture of the black they now get.
void Compensator::forget(int y, int x0, int x1) noexcept {
  for (std::size_t r = row_runs_[static_cast<std::size_t>(y)]; r < row_runs_[static_cast<std::size_t>(y) + 1]; ++r) {
    const Run& run = runs_[r];
    for (int x = std::max(run.x0, x0); x < std::min(run.x1, x1); ++x) {
      const std::size_t p = run.first + static_cast<std::size_t>(x - run.x0);
      for (auto& channel : state_[p / kernel::kLanes].radiance) channel[p % kernel::kLanes] = kernel::kNoRadiance;
    }
  }
}

// The atlas's part of a surface change, pixel by pixel in projector order (a pixel
// may fetch what its neighbour just stored): the last A goes to the voxel the pixel
// leaves, the new voxel's A (or A(0)) comes in; one pixel in kAtlasStride also
// writes its A back every step, so the atlas is at most that many steps behind.
void Compensator::atlas_fixup(const kernel::StepConstants& k, std::size_t first, int count, std::size_t projector_first,
                              kernel::Tile& t, kernel::Counts& counts) noexcept {
  const std::size_t phase = (step_count_ - 1) % kAtlasStride;
  for (int i = 0; i < count; ++i) {
    const std::size_t p = first + static_cast<std::size_t>(i);
    kernel::StateBlock& s = state_[p / kernel::kLanes];
    const std::size_t l = p % kernel::kLanes;
    const std::uint32_t previous = s.key[l];
    const std::uint32_t key = t.key[i];
    const bool lit_before = s.radiance[0][l] != kernel::kNoRadiance;
    const float latest[3] = {t.a_updated[0][i] / kernel::kFixed, t.a_updated[1][i] / kernel::kFixed,
                             t.a_updated[2][i] / kernel::kFixed};
    if (k.update && lit_before && previous != 0 &&
        (projector_first + static_cast<std::size_t>(i)) % kAtlasStride == phase)
      (void)atlas_->store(previous, latest);  // a full probe window drops the estimate: A is relearnt
    if (!kernel::has_surface(t.distance[i], key)) {
      if (previous != 0) (void)atlas_->store(previous, latest);
      s.key[l] = 0;
      continue;
    }
    if (key == previous) continue;
    if (previous != 0 && lit_before) (void)atlas_->store(previous, latest);
    const float* stored = atlas_->find(key);
    for (int c = 0; c < 3; ++c) {
      const float a0 = k.prior ? std::clamp(std::floor(k.a0 * t.prior[i] + 0.5f), k.a_min, k.a_max) : k.a0;
      const float a = stored != nullptr ? std::clamp(std::round(stored[c] * kernel::kFixed), k.a_min, k.a_max) : a0;
      s.a[c][l] = static_cast<std::uint16_t>(a);
    }
    counts.reset += previous != 0 ? 1 : 0;
    s.key[l] = key;
  }
}

// A for each pixel of a tile from the surface memory: A(0) (times the printed
// prior) times the ratio learnt for the surface point the pixel sees now.
void Compensator::surface_fetch(const kernel::StepConstants& k, std::size_t first, int count,
                                kernel::Tile& t) noexcept {
  std::uint32_t last_key = 0;
  const float* last = nullptr;
  for (int i = 0; i < count; ++i) {
    const std::size_t p = first + static_cast<std::size_t>(i);
    kernel::StateBlock& s = state_[p / kernel::kLanes];
    const std::size_t l = p % kernel::kLanes;
    const std::uint32_t key = t.key[i];
    if (!kernel::has_surface(t.distance[i], key)) {
      s.key[l] = 0;
      continue;
    }
    const float a0 = k.prior ? std::clamp(std::floor(k.a0 * t.prior[i] + 0.5f), k.a_min, k.a_max) : k.a0;
    // Neighbouring pixels often share a voxel (about two pixels wide): one lookup.
    if (key != last_key) {
      last_key = key;
      last = surface_->find(key);
    }
    const float* ratio = last;
    for (int c = 0; c < 3; ++c) {
      const float a = ratio != nullptr ? std::clamp(std::round(a0 * ratio[c]), k.a_min, k.a_max) : a0;
      s.a[c][l] = static_cast<std::uint16_t>(a);
    }
    s.key[l] = key;
  }
}

Status Compensator::learn(const Observation& o, LearnStats& stats) noexcept {
  stats = LearnStats{};
  if (surface_ == nullptr)
    return Status::error(ErrorCode::invalid_argument, "compensator: learn() needs a surface memory");
  const cv::Size cam(camera_width_, camera_height_);
  const auto camera_plane = [&](const cv::Mat& m, int type) {
    return m.type() == type && m.size() == cam && m.isContinuous();
  };
  if (!camera_plane(o.capture, CV_8UC3) || !camera_plane(o.distance_mm, CV_32F) || !camera_plane(o.surface_key, CV_32S))
    return Status::error(ErrorCode::invalid_argument,
                         "compensator: an observation needs a %dx%d capture (CV_8UC3), distance (CV_32F) and "
                         "surface key (CV_32S), continuous",
                         cam.width, cam.height);
  const bool foreshortening = options_.foreshortening && options_.method == Method::proposed;
  if (foreshortening && !camera_plane(o.cos_incidence, CV_32F))
    return Status::error(ErrorCode::invalid_argument, "compensator: foreshortening needs a %dx%d CV_32F cos_incidence",
                         cam.width, cam.height);
  if (!o.reflectance_prior.empty() && !camera_plane(o.reflectance_prior, CV_32F))
    return Status::error(ErrorCode::invalid_argument, "compensator: the reflectance prior must be %dx%d CV_32F",
                         cam.width, cam.height);
  const auto projector_frame = [&](const cv::Mat& m) {
    return m.type() == CV_8UC3 && m.cols == projector_width_ && m.rows == projector_height_;
  };
  if (!projector_frame(o.shown[0]) || !(o.shown[1].empty() || projector_frame(o.shown[1])) ||
      !(o.first_share >= 0.f && o.first_share <= 1.f))
    return Status::error(ErrorCode::invalid_argument,
                         "compensator: the frames shown must be %dx%d CV_8UC3 with a share in [0, 1]", projector_width_,
                         projector_height_);
  const float share0 = o.shown[1].empty() ? 1.f : o.first_share;
  const float share1 = 1.f - share0;
  const float a_min = options_.min_reflectance, a_max = options_.max_reflectance;
  const float a0 = fixed_initial_reflectance() / kernel::kFixed;
  const float saturation = static_cast<float>(options_.saturation_level);
  const auto* capture = o.capture.ptr<std::uint8_t>();
  const auto* distance = o.distance_mm.ptr<float>();
  const auto* keys = o.surface_key.ptr<std::int32_t>();
  const float* cos_t = foreshortening ? o.cos_incidence.ptr<float>() : nullptr;
  const float* prior = o.reflectance_prior.empty() ? nullptr : o.reflectance_prior.ptr<float>();
  const cv::Rect full(0, 0, projector_width_, projector_height_);
  const cv::Rect roi = o.roi.empty() ? full : (o.roi & full);
  constexpr auto kLanes = static_cast<std::size_t>(kernel::kLanes);
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const std::uint8_t* row0 = o.shown[0].ptr<std::uint8_t>(y);
    const std::uint8_t* row1 = o.shown[1].empty() ? row0 : o.shown[1].ptr<std::uint8_t>(y);
    for (std::size_t r = row_runs_[static_cast<std::size_t>(y)]; r < row_runs_[static_cast<std::size_t>(y) + 1]; ++r) {
      const Run& run = runs_[r];
      for (int x = std::max(run.x0, roi.x); x < std::min(run.x1, roi.x + roi.width); ++x) {
        const std::size_t p = run.first + static_cast<std::size_t>(x - run.x0);
        const auto c = static_cast<std::size_t>(camera_[p]);
        const float d = distance[c];
        const auto key = static_cast<std::uint32_t>(keys[c]);
        if (!kernel::has_surface(d, key)) continue;
        // The light the frames shown gave this pixel: L = V P / s + E, with s the
        // step's (d(t) / d)^2 (and foreshortening), from the stored V^-1 as the
        // step computed P from it: L = (V^-1)^-1 (P scale / s + V^-1 E scale).
        const kernel::ModelBlock& m = model_[p / kLanes];
        const std::size_t l = p % kLanes;
        const float ratio_d = d * m.inv_distance[l];
        float s = options_.method == Method::proposed ? ratio_d * ratio_d : 1.f;
        if (foreshortening) s *= (plane_distance_ * m.inv_distance[l]) / std::max(cos_t[c], options_.min_cos);
        float mi[9];
        for (int e = 0; e < 9; ++e) mi[e] = m.v_inv[e][l];
        const float adj[9] = {
            mi[4] * mi[8] - mi[5] * mi[7], mi[2] * mi[7] - mi[1] * mi[8], mi[1] * mi[5] - mi[2] * mi[4],
            mi[5] * mi[6] - mi[3] * mi[8], mi[0] * mi[8] - mi[2] * mi[6], mi[2] * mi[3] - mi[0] * mi[5],
            mi[3] * mi[7] - mi[4] * mi[6], mi[1] * mi[6] - mi[0] * mi[7], mi[0] * mi[4] - mi[1] * mi[3]};
        const float det = mi[0] * adj[0] + mi[1] * adj[3] + mi[2] * adj[6];
        if (!(std::abs(det) > 1.f)) continue;  // a singular V^-1: no valid calibration gives one
        float b[3];
        for (int ch = 0; ch < 3; ++ch) {
          const float shown = share0 * row0[3 * x + ch] + share1 * row1[3 * x + ch];
          b[ch] = (shown / 255.f) * matrix_scale_ / s + static_cast<float>(m.v_inv_e[ch][l]);
        }
        const float pri = prior != nullptr ? (prior[c] == prior[c] ? std::clamp(prior[c], 0.f, 16.f) : 1.f) : 1.f;
        const float base = std::clamp(a0 * pri, a_min, a_max);  // A(0) here
        const float* stored = surface_->find(key);
        // Only against an A learnt here before: A(0) is grey, a print need not be.
        const bool test_occlusion = options_.occlusion_spread > 0 && stored != nullptr;
        float ratio[3], raw[3];
        int lit_channels = 0;
        bool any_observed = false, clipped = false;
        for (int ch = 0; ch < 3; ++ch) {
          const float light = (adj[3 * ch] * b[0] + adj[3 * ch + 1] * b[1] + adj[3 * ch + 2] * b[2]) / det;
          const float current = base * (stored != nullptr ? stored[ch] : 1.f);
          ratio[ch] = current / base;
          if (!(light >= options_.min_radiance)) continue;  // not lit: A is not observable
          const float measured = capture[3 * c + static_cast<std::size_t>(ch)];
          float a = (measured / 255.f) / light;
          if (test_occlusion) {
            raw[ch] = (a + kOcclusionFloor) / (current + kOcclusionFloor);
            ++lit_channels;
          }
          if (measured >= saturation) {  // clipped: C / L only bounds A from below
            a = std::max(a, current);
            clipped = true;
          }
          a = std::clamp(a, current / options_.max_step_ratio, current * options_.max_step_ratio);
          a = std::clamp(a, a_min, a_max);
          ratio[ch] = a / base;
          any_observed = true;
        }
        if (!any_observed) {
          ++stats.unlit;
          continue;
        }
        if (test_occlusion && lit_channels == 3 &&
            std::max({raw[0], raw[1], raw[2]}) > options_.occlusion_spread * std::min({raw[0], raw[1], raw[2]})) {
          ++stats.occluded;  // something the model does not predict: not the surface's A
          mask(static_cast<std::size_t>(y) * static_cast<std::size_t>(projector_width_) + static_cast<std::size_t>(x));
          continue;
        }
        ++stats.observed;
        stats.saturated += clipped ? 1 : 0;
        if (!surface_->store(key, ratio)) ++stats.dropped;
      }
    }
  }
  return Status::ok();
}

void Compensator::process(const CompensationFrame& frame, const kernel::StepConstants& k, std::size_t first, int count,
                          int y, int x, std::uint8_t* row, kernel::Tile& tile, kernel::Counts& counts) noexcept {
  gather(frame, first, count, tile);
  if (surface_ != nullptr) {
    surface_fetch(k, first, count, tile);
    kernel::project(k, tile, model_.data(), state_.data(), first, count, path_, counts);
  } else if (atlas_ == nullptr) {
    kernel::update_and_project(k, tile, model_.data(), state_.data(), first, count, path_, counts);
  } else {
    kernel::update_reflectance(k, tile, state_.data(), first, count, path_, counts);
    const std::size_t j0 =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(projector_width_) + static_cast<std::size_t>(x);
    atlas_fixup(k, first, count, j0, tile, counts);
    kernel::project(k, tile, model_.data(), state_.data(), first, count, path_, counts);
  }
  // A word per pixel, each overwriting the byte its predecessor wrote past its own
  // three; the last pixel writes three, so nothing beyond the stretch changes.
  std::uint8_t* o = row + 3 * x;
  for (int i = 0; i + 1 < count; ++i) std::memcpy(o + 3 * i, &tile.out[i], 4);
  std::memcpy(o + 3 * (count - 1), &tile.out[count - 1], 3);
}

Status Compensator::step(const CompensationFrame& frame, cv::Mat& out, StepStats& stats) noexcept {
  FABMARK_TRY(check(frame, out));
  stats = StepStats{};
  const cv::Rect full(0, 0, projector_width_, projector_height_);
  const cv::Rect roi = frame.roi.empty() ? full : (frame.roi & full);
  const int roi_x1 = roi.x + roi.width;

  if (surface_ != nullptr && !frame.capture.empty())
    return Status::error(ErrorCode::invalid_argument,
                         "compensator: with a surface memory, captures go to learn(), not step()");
  kernel::StepConstants k;
  k.update = !frame.capture.empty();
  k.reset_on_change = atlas_ == nullptr && surface_ == nullptr;
  k.proposed = options_.method == Method::proposed;
  k.foreshortening = k.proposed && options_.foreshortening;
  k.prior = !frame.reflectance_prior.empty();
  k.a0 = fixed_initial_reflectance();
  // Bounds in fixed point; the top stays below kNoRadiance's value.
  k.a_min = std::max(1.f, options_.min_reflectance * kernel::kFixed);
  k.a_max = std::min(65534.f, options_.max_reflectance * kernel::kFixed);
  k.ratio = options_.max_step_ratio;
  k.inv_ratio = 1.f / options_.max_step_ratio;
  k.saturation = static_cast<float>(options_.saturation_level);
  k.min_radiance = options_.min_radiance * kernel::kFixed;
  k.unscale = 1.f / matrix_scale_;
  k.plane_distance = plane_distance_;
  k.min_cos = options_.min_cos;
  ++step_count_;

  kernel::Tile tile{};  // zeroed once: planes a step does not gather are read but never used
  kernel::Counts counts;
  constexpr auto kLanes = static_cast<std::size_t>(kernel::kLanes);
  for (int y = 0; y < projector_height_; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    Span& lit = lit_[static_cast<std::size_t>(y)];
    const bool in_roi = y >= roi.y && y < roi.y + roi.height;
    // What the last step lit outside this step's region: black now, and unlit.
    const Span keep = in_roi ? Span{std::max(lit.x0, roi.x), std::min(lit.x1, roi_x1)} : Span{};
    if (!lit.empty() && (keep.empty() || keep.x0 > lit.x0 || keep.x1 < lit.x1)) {
      for (const Span gone :
           {Span{lit.x0, keep.empty() ? lit.x1 : keep.x0}, Span{keep.empty() ? lit.x1 : keep.x1, lit.x1}}) {
        if (gone.empty()) continue;
        black(row, gone.x0, gone.x1);
        forget(y, gone.x0, gone.x1);
      }
    }
    if (!in_roi) {
      lit = Span{};
      continue;
    }
    // Visit the hull of this step's surface and what the last step lit in the region.
    const Span surface = frame.rows.empty() ? surface_span(frame, y, roi.x, roi_x1)
                                            : Span{std::max(frame.rows[static_cast<std::size_t>(y)].x0, roi.x),
                                                   std::min(frame.rows[static_cast<std::size_t>(y)].x1, roi_x1)};
    lit = surface;
    Span work = surface;
    if (!keep.empty()) work = work.empty() ? keep : Span{std::min(work.x0, keep.x0), std::max(work.x1, keep.x1)};
    int cursor = roi.x;  // columns before it are written
    if (!work.empty()) {
      for (std::size_t r = row_runs_[static_cast<std::size_t>(y)]; r < row_runs_[static_cast<std::size_t>(y) + 1];
           ++r) {
        const Run& run = runs_[r];
        const int lo = std::max(run.x0, roi.x), hi = std::min(run.x1, roi_x1);
        int x0 = std::max(lo, work.x0), x1 = std::min(hi, work.x1);
        if (x0 >= x1) continue;
        // Widened to whole blocks where the run and the region allow: the extra
        // pixels have no surface and were not lit (they give black and change
        // nothing), and the kernel then runs on whole vectors only.
        x0 = std::max(lo, x0 - static_cast<int>((run.first + static_cast<std::size_t>(x0 - run.x0)) % kLanes));
        x1 = std::min(hi, x1 + static_cast<int>(
                                   (kLanes - (run.first + static_cast<std::size_t>(x1 - run.x0)) % kLanes) % kLanes));
        black(row, cursor, x0);  // no calibrated camera pixel, or nothing to light: black
        for (int x = x0; x < x1; x += kernel::kTile) {
          const int count = std::min(kernel::kTile, x1 - x);
          process(frame, k, run.first + static_cast<std::size_t>(x - run.x0), count, y, x, row, tile, counts);
        }
        cursor = x1;
      }
    }
    black(row, cursor, roi_x1);
  }
  if (masked_count_ > 0) apply_masks(out);
  stats.masked = static_cast<int>(masked_count_);
  stats.lit = counts.lit;
  stats.clamped = counts.clamped;
  stats.saturated = counts.saturated;
  stats.reset = counts.reset;
  return Status::ok();
}

}  // namespace fabmark::compensation
