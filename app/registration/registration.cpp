// SPDX-License-Identifier: MIT
#include "app/registration/registration.hpp"

#include "app/registration/pose_steps.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace fabmark::registration {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

StereoConfig with_marker_sizes(StereoConfig c, const markers::MarkerLayout& layout) {
  if (c.marker_size_max_mm > 0 || layout.markers.empty()) return c;
  c.marker_size_min_mm = c.marker_size_max_mm = layout.markers.front().size;
  for (const auto& m : layout.markers) {
    c.marker_size_min_mm = std::min(c.marker_size_min_mm, m.size);
    c.marker_size_max_mm = std::max(c.marker_size_max_mm, m.size);
  }
  return c;
}

}  // namespace

const char* to_string(PoseStatus s) noexcept {
  switch (s) {
    case PoseStatus::ok: return "ok";
    case PoseStatus::ambiguous: return "ambiguous";
    case PoseStatus::not_found: return "not_found";
    case PoseStatus::uncertain: return "uncertain";
  }
  return "?";
}

Registration::Registration(const geometry::StereoPair& pair, const markers::MarkerLayout& layout,
                           const RegistrationConfig& config)
    : pair_(pair),
      layout_(layout),
      config_(config),
      left_detector_(config.detector, pair.left.width, pair.left.height),
      right_detector_(config.detector, pair.right.width, pair.right.height),
      matcher_(pair, with_marker_sizes(config.stereo, layout)),
      identifier_(layout, config.identification),
      motion_(layout.centroid()) {
  const std::size_t m = layout_.markers.size();
  measured_.reserve(static_cast<std::size_t>(config.stereo.max_points));
  observations_.reserve(m);
  observed_marker_.reserve(m);
  used_.reserve(m);
  uncertain_used_.reserve(m);
  left_windows_.reserve(m);
  right_windows_.reserve(m);
  predicted_left_.resize(m);
  predicted_right_.resize(m);
  predicted_diameter_.resize(m);
  for (auto* g : {&guesses_left_, &guesses_right_}) g->reserve(m);
  for (auto* c : {&corners_left_, &corners_right_}) c->resize(m);
  for (auto* f : {&found_left_, &found_right_}) f->resize(m);
  guess_marker_.reserve(m);
  taken_left_.resize(static_cast<std::size_t>(config.detector.max_detections));
  taken_right_.resize(static_cast<std::size_t>(config.detector.max_detections));
}

const PoseEstimate& Registration::estimate(const cv::Mat& left, const cv::Mat& right) {
  motion_.missed();
  return process(left, right);
}

const PoseEstimate& Registration::process(const cv::Mat& left, const cv::Mat& right, std::int64_t exposure_time) {
  const auto t0 = Clock::now();
  const std::int64_t time = exposure_time >= 0 ? exposure_time : pairs_;
  ++pairs_;
  estimate_ = {};
  used_.clear();
  has_uncertain_ = false;
  const bool has_prior = config_.tracking && motion_.has_pose();
  if (has_prior) from_ = motion_.predict(time);
  bool tracked = has_prior && (track_corners(left, right) || track(left, right));
  if (!tracked) full(left, right);
  // Full identification found nothing better than the prediction's uncertain pose:
  // report that one (it says why there is no pose), not "not found".
  if (!tracked && has_uncertain_ && estimate_.status != PoseStatus::ok && estimate_.status != PoseStatus::uncertain) {
    const FrameTimings timings = estimate_.timings;
    estimate_ = uncertain_;
    estimate_.timings = timings;
    used_.assign(uncertain_used_.begin(), uncertain_used_.end());
    tracked = true;
  }
  estimate_.tracked = tracked;
  motion_.observe(estimate_.status == PoseStatus::ok, estimate_.pose, time);
  estimate_.timings.total = ms_since(t0);
  return estimate_;
}

bool Registration::track_corners(const cv::Mat& left, const cv::Mat& right) {
  auto t0 = Clock::now();
  guesses_left_.clear();
  guesses_right_.clear();
  guess_marker_.clear();
  observations_.clear();
  observed_marker_.clear();
  for (std::size_t i = 0; i < layout_.markers.size(); ++i) {
    const auto& mk = layout_.markers[i];
    const Eigen::Vector3d Xl = from_.apply(mk.centre);
    if ((from_.R * mk.normal).dot(Xl) >= 0) continue;
    const Eigen::Vector3d t = from_.R * mk.tangent * mk.size, b = from_.R * mk.bitangent() * mk.size;
    markers::MarkerDetector::CornerGuess gl, gr;
    bool ok = true;
    // The marker plane's image: central differences over +-s/2 along t and b.
    for (int cam = 0; cam < 2 && ok; ++cam) {
      const geometry::PinholeCamera& c = cam == 0 ? pair_.left : pair_.right;
      const geometry::RigidTransform& T = cam == 0 ? geometry::RigidTransform{} : pair_.right_from_left;
      const auto p0 = c.project(T.apply(Xl));
      const auto pa = c.project(T.apply(Xl + 0.5 * t)), pb = c.project(T.apply(Xl + 0.5 * b));
      const auto ma = c.project(T.apply(Xl - 0.5 * t)), mb = c.project(T.apply(Xl - 0.5 * b));
      if (!p0 || !pa || !pb || !ma || !mb || !c.contains(*p0, 4)) {
        ok = false;
        break;
      }
      auto& g = cam == 0 ? gl : gr;
      g.centre = *p0;
      g.shape.col(0) = *pa - *ma;
      g.shape.col(1) = *pb - *mb;
    }
    if (!ok) continue;
    guesses_left_.push_back(gl);
    guesses_right_.push_back(gr);
    guess_marker_.push_back(static_cast<int>(i));
  }
  if (static_cast<int>(guess_marker_.size()) < config_.track_min_markers) return false;
  left_detector_.refine_at(left, guesses_left_, corners_left_, found_left_);
  right_detector_.refine_at(right, guesses_right_, corners_right_, found_right_);
  estimate_.timings.detect = ms_since(t0);
  t0 = Clock::now();
  int both = 0;
  for (std::size_t k = 0; k < guess_marker_.size(); ++k) {
    const bool a =
        found_left_[k] && (corners_left_[k].centre - guesses_left_[k].centre).norm() <= config_.track_gate_px;
    const bool b =
        found_right_[k] && (corners_right_[k].centre - guesses_right_[k].centre).norm() <= config_.track_gate_px;
    if (!a && !b) continue;
    MarkerObservation o;
    o.model = layout_.markers[static_cast<std::size_t>(guess_marker_[k])].centre;
    if (a) o.px_left = corners_left_[k].centre, o.has_left = true;
    if (b) o.px_right = corners_right_[k].centre, o.has_right = true;
    both += a && b ? 1 : 0;
    observations_.push_back(o);
    observed_marker_.push_back(guess_marker_[k]);
  }
  estimate_.detections_left = static_cast<int>(
      std::count(found_left_.begin(), found_left_.begin() + static_cast<std::ptrdiff_t>(guess_marker_.size()), 1));
  estimate_.detections_right = static_cast<int>(
      std::count(found_right_.begin(), found_right_.begin() + static_cast<std::ptrdiff_t>(guess_marker_.size()), 1));
  if (both < config_.track_min_markers) return false;
  return accept_track(from_);
}

bool Registration::accept_track(const geometry::RigidTransform& from) {
  const auto t0 = Clock::now();
  RefinedPose r;
  const bool kept = refine_tracked(pair_, config_, observations_, observed_marker_, from, r);
  estimate_.timings.refine += ms_since(t0);
  if (!kept) return false;
  conclude(r);
  if (estimate_.status == PoseStatus::ok) return true;
  // An uncertain pose from the prediction: full identification may find more
  // markers; kept in case it does not.
  uncertain_ = estimate_;
  uncertain_used_.assign(used_.begin(), used_.end());
  has_uncertain_ = true;
  return false;
}

void Registration::conclude(const RefinedPose& r) {
  conclude_pose(pair_, layout_, config_, observations_, r, estimate_);
  used_.assign(observed_marker_.begin(), observed_marker_.end());
}

bool Registration::track(const cv::Mat& left, const cv::Mat& right) {
  auto t0 = Clock::now();
  left_windows_.clear();
  right_windows_.clear();
  observations_.clear();
  observed_marker_.clear();
  const std::size_t m = layout_.markers.size();
  std::size_t visible = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const auto& mk = layout_.markers[i];
    const Eigen::Vector3d Xl = from_.apply(mk.centre);
    const Eigen::Vector3d nl = from_.R * mk.normal;
    predicted_diameter_[i] = 0;
    if (nl.dot(Xl) >= 0) continue;  // facing away from the left camera
    const Eigen::Vector3d Xr = pair_.right_from_left.apply(Xl);
    const auto pl = pair_.left.project(Xl);
    const auto pr = pair_.right.project(Xr);
    if (!pl || !pr || !pair_.left.contains(*pl) || !pair_.right.contains(*pr)) continue;
    predicted_left_[i] = *pl;
    predicted_right_[i] = *pr;
    const double diameter = pair_.left.fx * mk.size / Xl.z();
    predicted_diameter_[i] = diameter;
    const int half = static_cast<int>(std::ceil(0.5 * config_.track_window * diameter + config_.track_gate_px));
    left_windows_.emplace_back(static_cast<int>(pl->x()) - half, static_cast<int>(pl->y()) - half, 2 * half + 1,
                               2 * half + 1);
    right_windows_.emplace_back(static_cast<int>(pr->x()) - half, static_cast<int>(pr->y()) - half, 2 * half + 1,
                                2 * half + 1);
    ++visible;
  }
  if (static_cast<int>(visible) < config_.track_min_markers) return false;
  const auto dl = left_detector_.detect_in(left, left_windows_);
  const auto dr = right_detector_.detect_in(right, right_windows_);
  estimate_.detections_left = static_cast<int>(dl.size());
  estimate_.detections_right = static_cast<int>(dr.size());
  estimate_.timings.detect = ms_since(t0);
  t0 = Clock::now();
  std::fill(taken_left_.begin(), taken_left_.end(), 0);
  std::fill(taken_right_.begin(), taken_right_.end(), 0);
  int both = 0;
  for (std::size_t i = 0; i < m; ++i) {
    if (predicted_diameter_[i] <= 0) continue;
    const int a = nearest_free(dl, taken_left_, predicted_left_[i], config_.track_gate_px);
    const int b = nearest_free(dr, taken_right_, predicted_right_[i], config_.track_gate_px);
    if (a < 0 && b < 0) continue;
    MarkerObservation o;
    o.model = layout_.markers[i].centre;
    if (a >= 0) o.px_left = dl[static_cast<std::size_t>(a)].centre, o.has_left = true;
    if (b >= 0) o.px_right = dr[static_cast<std::size_t>(b)].centre, o.has_right = true;
    if (a >= 0) taken_left_[static_cast<std::size_t>(a)] = 1;
    if (b >= 0) taken_right_[static_cast<std::size_t>(b)] = 1;
    both += (a >= 0 && b >= 0) ? 1 : 0;
    observations_.push_back(o);
    observed_marker_.push_back(static_cast<int>(i));
  }
  if (both < config_.track_min_markers) return false;
  return accept_track(from_);
}

void Registration::readmit(std::span<const markers::MarkerDetection> left,
                           std::span<const markers::MarkerDetection> right, const geometry::RigidTransform& pose,
                           double gate_px) {
  // Markers missed by stereo matching or left out of the winning clique still
  // constrain the pose wherever a detection sits on their projection.
  observations_.clear();
  observed_marker_.clear();
  std::fill(taken_left_.begin(), taken_left_.end(), 0);
  std::fill(taken_right_.begin(), taken_right_.end(), 0);
  readmit_markers(pair_, layout_, left, right, pose, gate_px, taken_left_, taken_right_, observations_,
                  observed_marker_);
}

int Registration::absent_markers(std::span<const markers::MarkerDetection> left,
                                 std::span<const markers::MarkerDetection> right, const geometry::RigidTransform& pose,
                                 std::span<const int> assignment) const {
  const Eigen::Vector3d right_centre = -(pair_.right_from_left.R.transpose() * pair_.right_from_left.t);
  const double cos_max = std::cos(config_.absent_view_angle_deg * std::numbers::pi / 180.0);
  int absent = 0;
  for (std::size_t i = 0; i < layout_.markers.size(); ++i) {
    if (std::find(assignment.begin(), assignment.end(), static_cast<int>(i)) != assignment.end()) continue;
    const auto& mk = layout_.markers[i];
    const Eigen::Vector3d X = pose.apply(mk.centre), n = pose.R * mk.normal;
    if (n.dot(-X.normalized()) < cos_max || n.dot((right_centre - X).normalized()) < cos_max) continue;
    const auto pl = pair_.left.project(X);
    const auto pr = pair_.right.project(pair_.right_from_left.apply(X));
    const double diameter = pair_.left.fx * mk.size / X.z();
    const double margin = diameter;  // the whole ring inside the image
    if (!pl || !pr || !pair_.left.contains(*pl, margin) || !pair_.right.contains(*pr, margin)) continue;
    const double gate = 0.5 * diameter + config_.inlier_px;
    bool seen = false;
    for (const auto& d : left) seen = seen || (d.centre - *pl).norm() <= gate;
    for (const auto& d : right) seen = seen || (d.centre - *pr).norm() <= gate;
    absent += seen ? 0 : 1;
  }
  return absent;
}

bool Registration::choose_by_absent_markers(std::span<const markers::MarkerDetection> left,
                                            std::span<const markers::MarkerDetection> right,
                                            geometry::RigidTransform& chosen) {
  const int n = identifier_.candidate_count();
  if (n < 2) return false;
  int best = -1, best_absent = 0, second_absent = 0;
  for (int k = 0; k < n; ++k) {
    identifier_.choose_candidate(k);
    const int a = absent_markers(left, right, identifier_.candidate_pose(k), identifier_.assignment());
    if (best < 0 || a < best_absent) {
      second_absent = best < 0 ? a + 1000 : best_absent;
      best = k, best_absent = a;
    } else {
      second_absent = std::min(second_absent, a);
    }
  }
  if (second_absent - best_absent < config_.absent_margin) return false;
  identifier_.choose_candidate(best);
  chosen = identifier_.candidate_pose(best);
  return true;
}

void Registration::full(const cv::Mat& left, const cv::Mat& right) {
  estimate_ = {};
  used_.clear();  // an uncertain tracking pose may have set them
  auto t0 = Clock::now();
  const auto dl = left_detector_.detect(left);
  const auto dr = right_detector_.detect(right);
  estimate_.detections_left = static_cast<int>(dl.size());
  estimate_.detections_right = static_cast<int>(dr.size());
  estimate_.timings.detect = ms_since(t0);
  t0 = Clock::now();
  const auto points = matcher_.match(dl, dr);
  estimate_.stereo_points = static_cast<int>(points.size());
  measured_.clear();
  for (const auto& p : points) measured_.push_back(p.point_left);
  estimate_.timings.stereo = ms_since(t0);
  t0 = Clock::now();
  const Identification id = identifier_.identify(measured_);
  estimate_.timings.identify = ms_since(t0);
  if (id.status == IdentificationStatus::not_found) return;
  geometry::RigidTransform start = id.pose;
  if (id.status == IdentificationStatus::ambiguous && !choose_by_absent_markers(dl, dr, start)) {
    estimate_.status = PoseStatus::ambiguous;
    return;
  }
  t0 = Clock::now();
  // First refine on the identified stereo points, then re-admit every layout
  // marker whose projection has a detection, and refine again.
  observations_.clear();
  observed_marker_.clear();
  const auto assignment = identifier_.assignment();
  for (std::size_t k = 0; k < points.size() && k < assignment.size(); ++k) {
    if (assignment[k] < 0) continue;
    observations_.push_back({layout_.markers[static_cast<std::size_t>(assignment[k])].centre, points[k].px_left,
                             points[k].px_right, true, true});
    observed_marker_.push_back(assignment[k]);
  }
  const std::size_t identified = observations_.size();
  const RefinedPose first = refine_pose(pair_, observations_, start);
  estimate_.identified_markers = static_cast<int>(identified);
  estimate_.identified_rms_px = first.rms_px;
  // Verification: the identified markers must re-project onto their own detections.
  if (first.rms_px > config_.accept_rms_px) return;
  readmit(dl, dr, first.pose, config_.inlier_px);
  if (observations_.size() < identified) return;  // the pose does not explain its own markers
  const RefinedPose r = refine_pose(pair_, observations_, first.pose);
  estimate_.timings.refine = ms_since(t0);
  if (r.rms_px > config_.accept_rms_px) return;
  conclude(r);
}

}  // namespace fabmark::registration
