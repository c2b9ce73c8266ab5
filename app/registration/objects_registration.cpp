// SPDX-License-Identifier: MIT
#include "app/registration/objects_registration.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "app/registration/pose_steps.hpp"

namespace fabmark::registration {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// The stereo matcher's depth check by ring size, over every layout's sizes.
StereoConfig with_marker_sizes(StereoConfig c, std::span<const markers::MarkerLayout> layouts) {
  if (c.marker_size_max_mm > 0) return c;
  bool any = false;
  for (const auto& layout : layouts)
    for (const auto& m : layout.markers) {
      c.marker_size_min_mm = any ? std::min(c.marker_size_min_mm, m.size) : m.size;
      c.marker_size_max_mm = any ? std::max(c.marker_size_max_mm, m.size) : m.size;
      any = true;
    }
  return c;
}

// Proposals one prediction may make in one image: the detections within the
// gate. Rings are at least a ring apart, so more than a few is clutter.
constexpr std::size_t kProposalsPerPrediction = 4;

std::uint64_t bit(int point) noexcept { return point < 64 ? std::uint64_t{1} << point : 0; }

}  // namespace

ObjectsRegistration::Object::Object(const markers::MarkerLayout& l, const IdentificationConfig& c)
    : layout(l), identifier(l, c), motion(l.centroid()) {
  const std::size_t m = layout.markers.size();
  observations.reserve(m);
  observed_marker.reserve(m);
  predicted_left.resize(m);
  predicted_right.resize(m);
  predicted_diameter.resize(m);
  predicted.resize(m);
  match_left.resize(m);
  match_right.resize(m);
}

ObjectsRegistration::ObjectsRegistration(const geometry::StereoPair& pair,
                                         std::span<const markers::MarkerLayout> layouts,
                                         const RegistrationConfig& config)
    : pair_(pair),
      config_(config),
      left_detector_(config.detector, pair.left.width, pair.left.height),
      right_detector_(config.detector, pair.right.width, pair.right.height),
      matcher_(pair, with_marker_sizes(config.stereo, layouts)) {
  objects_.reserve(layouts.size());
  std::size_t markers = 0;
  for (const auto& layout : layouts) {
    objects_.emplace_back(layout, config.identification);
    markers += layout.markers.size();
  }
  estimates_.resize(layouts.size());
  const auto detections = static_cast<std::size_t>(config.detector.max_detections);
  for (auto* v : {&left_, &right_, &free_left_, &free_right_}) v->reserve(detections);
  for (auto* v : {&free_left_index_, &free_right_index_}) v->reserve(detections);
  for (auto* v : {&taken_left_, &taken_right_, &scratch_left_, &scratch_right_, &assigned_}) v->reserve(detections);
  left_windows_.reserve(markers);
  right_windows_.reserve(markers);
  proposals_.reserve(markers * kProposalsPerPrediction);
  const auto points = static_cast<std::size_t>(config.stereo.max_points);
  points_.reserve(points);
  measured_.reserve(points);
  measured_point_.reserve(points);
  point_taken_.reserve(points);
}

void ObjectsRegistration::reset() noexcept {
  for (Object& o : objects_) {
    o.has_last = false;
    o.motion.missed();
  }
}

void ObjectsRegistration::begin_frame() {
  for (Object& o : objects_) {
    o.done = false;
    o.rivalled = false;
    o.estimate = {};
    o.observations.clear();
    o.observed_marker.clear();
    o.id_status = IdentificationStatus::not_found;
    o.id_size = 0;
    o.id_points = 0;
  }
  taken_left_.assign(left_.size(), 0);
  taken_right_.assign(right_.size(), 0);
}

std::span<const PoseEstimate> ObjectsRegistration::process(const cv::Mat& left, const cv::Mat& right,
                                                           std::int64_t exposure_time) {
  const auto t0 = Clock::now();
  const std::int64_t time = exposure_time >= 0 ? exposure_time : pairs_;
  ++pairs_;
  timings_ = {};
  windowed_ = false;
  for (Object& o : objects_) {
    o.has_last = config_.tracking && o.motion.has_pose();
    if (o.has_last) o.from = o.motion.predict(time);
  }
  const bool all_tracked = config_.tracking && !objects_.empty() &&
                           std::all_of(objects_.begin(), objects_.end(), [](const Object& o) { return o.has_last; });
  if (all_tracked && detect_windows(left, right)) {
    begin_frame();
    windowed_ = track_all();
  }
  if (!windowed_) {
    detect_all(left, right);
    begin_frame();
    if (config_.tracking) track_all();
    identify_rest();
  }
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    Object& o = objects_[k];
    o.motion.observe(o.estimate.status == PoseStatus::ok, o.estimate.pose, time);
    if (o.estimate.status != PoseStatus::ok && o.estimate.status != PoseStatus::uncertain) {
      o.observations.clear();
      o.observed_marker.clear();
    }
    o.estimate.detections_left = static_cast<int>(left_.size());
    o.estimate.detections_right = static_cast<int>(right_.size());
    estimates_[k] = o.estimate;
  }
  timings_.total = ms_since(t0);
  for (PoseEstimate& e : estimates_) e.timings = timings_;
  return estimates_;
}

void ObjectsRegistration::predict(Object& o) const {
  for (std::size_t i = 0; i < o.layout.markers.size(); ++i) {
    const auto& mk = o.layout.markers[i];
    o.predicted[i] = 0;
    o.match_left[i] = o.match_right[i] = -1;
    const Eigen::Vector3d Xl = o.from.apply(mk.centre);
    if ((o.from.R * mk.normal).dot(Xl) >= 0) continue;  // facing away from IR-left
    const auto pl = pair_.left.project(Xl);
    const auto pr = pair_.right.project(pair_.right_from_left.apply(Xl));
    if (!pl || !pr || !pair_.left.contains(*pl) || !pair_.right.contains(*pr)) continue;
    o.predicted_left[i] = *pl;
    o.predicted_right[i] = *pr;
    o.predicted_diameter[i] = pair_.left.fx * mk.size / Xl.z();
    o.predicted[i] = 1;
  }
}

bool ObjectsRegistration::detect_windows(const cv::Mat& left, const cv::Mat& right) {
  const auto t0 = Clock::now();
  left_windows_.clear();
  right_windows_.clear();
  for (Object& o : objects_) {
    predict(o);
    int visible = 0;
    for (std::size_t i = 0; i < o.layout.markers.size(); ++i) {
      if (!o.predicted[i]) continue;
      const int half =
          static_cast<int>(std::ceil(0.5 * config_.track_window * o.predicted_diameter[i] + config_.track_gate_px));
      const auto window = [half](const Eigen::Vector2d& p) {
        return cv::Rect(static_cast<int>(p.x()) - half, static_cast<int>(p.y()) - half, 2 * half + 1, 2 * half + 1);
      };
      left_windows_.push_back(window(o.predicted_left[i]));
      right_windows_.push_back(window(o.predicted_right[i]));
      ++visible;
    }
    if (visible < config_.track_min_markers) return false;  // it cannot track: detect everything
  }
  const auto dl = left_detector_.detect_in(left, left_windows_);
  const auto dr = right_detector_.detect_in(right, right_windows_);
  left_.assign(dl.begin(), dl.end());
  right_.assign(dr.begin(), dr.end());
  timings_.detect += ms_since(t0);
  return true;
}

void ObjectsRegistration::detect_all(const cv::Mat& left, const cv::Mat& right) {
  const auto t0 = Clock::now();
  const auto dl = left_detector_.detect(left);
  const auto dr = right_detector_.detect(right);
  left_.assign(dl.begin(), dl.end());
  right_.assign(dr.begin(), dr.end());
  timings_.detect += ms_since(t0);
  for (Object& o : objects_)
    if (o.has_last) predict(o);
}

void ObjectsRegistration::assign(std::span<const markers::MarkerDetection> detections, bool left_image) {
  proposals_.clear();
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    const Object& o = objects_[k];
    if (!o.has_last) continue;
    for (std::size_t i = 0; i < o.layout.markers.size(); ++i) {
      if (!o.predicted[i]) continue;
      const Eigen::Vector2d& p = left_image ? o.predicted_left[i] : o.predicted_right[i];
      std::size_t made = 0;
      for (std::size_t d = 0; d < detections.size() && made < kProposalsPerPrediction; ++d) {
        const double distance = (detections[d].centre - p).norm();
        if (distance > config_.track_gate_px || proposals_.size() == proposals_.capacity()) continue;
        proposals_.push_back({distance, static_cast<int>(k), static_cast<int>(i), static_cast<int>(d)});
        ++made;
      }
    }
  }
  // Nearest pairs first, over every object: a ring between two objects' predictions
  // goes to the nearer, and each prediction takes one ring.
  std::sort(proposals_.begin(), proposals_.end(),
            [](const Proposal& a, const Proposal& b) { return a.distance < b.distance; });
  assigned_.assign(detections.size(), 0);
  for (const Proposal& p : proposals_) {
    Object& o = objects_[static_cast<std::size_t>(p.object)];
    int& match = (left_image ? o.match_left : o.match_right)[static_cast<std::size_t>(p.marker)];
    if (match >= 0 || assigned_[static_cast<std::size_t>(p.detection)]) continue;
    match = p.detection;
    assigned_[static_cast<std::size_t>(p.detection)] = 1;
  }
}

bool ObjectsRegistration::track_all() {
  assign(left_, true);
  assign(right_, false);
  bool all = true;
  for (Object& o : objects_) {
    if (!o.has_last) continue;
    const auto t0 = Clock::now();
    o.observations.clear();
    o.observed_marker.clear();
    int both = 0;
    for (std::size_t i = 0; i < o.layout.markers.size(); ++i) {
      const int a = o.match_left[i], b = o.match_right[i];
      if (a < 0 && b < 0) continue;
      MarkerObservation obs;
      obs.model = o.layout.markers[i].centre;
      if (a >= 0) obs.px_left = left_[static_cast<std::size_t>(a)].centre, obs.has_left = true;
      if (b >= 0) obs.px_right = right_[static_cast<std::size_t>(b)].centre, obs.has_right = true;
      both += a >= 0 && b >= 0 ? 1 : 0;
      o.observations.push_back(obs);
      o.observed_marker.push_back(static_cast<int>(i));
    }
    RefinedPose r;
    const bool kept = both >= config_.track_min_markers &&
                      refine_tracked(pair_, config_, o.observations, o.observed_marker, o.from, r);
    if (kept) {
      conclude_pose(pair_, o.layout, config_, o.observations, r, o.estimate);
      o.estimate.tracked = true;
    }
    timings_.refine += ms_since(t0);
    if (kept && o.estimate.status == PoseStatus::ok) {
      o.done = true;
      // Only the inliers' detections are taken: a dropped one may be another object's.
      for (std::size_t k = 0; k < o.observations.size(); ++k) {
        const auto i = static_cast<std::size_t>(o.observed_marker[k]);
        if (o.observations[k].has_left) taken_left_[static_cast<std::size_t>(o.match_left[i])] = 1;
        if (o.observations[k].has_right) taken_right_[static_cast<std::size_t>(o.match_right[i])] = 1;
      }
    } else {
      all = false;  // an uncertain tracked pose stays as the answer unless identification finds one
      if (!kept) o.estimate = {};
    }
  }
  return all;
}

void ObjectsRegistration::identify_rest() {
  if (std::all_of(objects_.begin(), objects_.end(), [](const Object& o) { return o.done; })) return;
  auto t0 = Clock::now();
  free_left_.clear();
  free_right_.clear();
  free_left_index_.clear();
  free_right_index_.clear();
  for (std::size_t i = 0; i < left_.size(); ++i)
    if (!taken_left_[i]) free_left_.push_back(left_[i]), free_left_index_.push_back(static_cast<int>(i));
  for (std::size_t i = 0; i < right_.size(); ++i)
    if (!taken_right_[i]) free_right_.push_back(right_[i]), free_right_index_.push_back(static_cast<int>(i));
  const auto points = matcher_.match(free_left_, free_right_);
  points_.assign(points.begin(), points.end());
  point_taken_.assign(points_.size(), 0);
  timings_.stereo += ms_since(t0);
  // Identification runs again only after a winner took points: when a winner's
  // refinement fails, the free points and the others' cliques are what they were.
  bool points_changed = true;
  for (;;) {
    if (points_changed) identify_on_free_points();
    // The winner: an identified clique larger than every other object's clique it
    // shares a point with (ties in size between disjoint cliques: the tighter fit).
    Object* winner = nullptr;
    for (Object& o : objects_) {
      if (o.done || o.id_status != IdentificationStatus::identified) continue;
      const bool unrivalled = std::none_of(objects_.begin(), objects_.end(), [&](const Object& p) {
        return &p != &o && !p.done && p.id_status != IdentificationStatus::not_found &&
               (p.id_points & o.id_points) != 0 && p.id_size >= o.id_size;
      });
      if (!unrivalled) continue;
      if (winner == nullptr || o.id_size > winner->id_size ||
          (o.id_size == winner->id_size && o.id_rms < winner->id_rms))
        winner = &o;
    }
    if (winner == nullptr) break;
    t0 = Clock::now();
    const bool found = refine_identified(*winner);
    timings_.refine += ms_since(t0);
    winner->done = true;
    if (found) take_identified();
    points_changed = found;
  }
  // What is left has no answer of its own: a clique another layout explains as
  // well is ambiguous between the objects, never given to one.
  for (Object& o : objects_) {
    if (o.done) continue;
    o.done = true;
    if (o.estimate.status == PoseStatus::uncertain) continue;  // tracking's uncertain pose says why
    o.estimate.status = o.id_status == IdentificationStatus::not_found ? PoseStatus::not_found : PoseStatus::ambiguous;
    o.rivalled = o.id_status == IdentificationStatus::identified;
    o.estimate.stereo_points = static_cast<int>(points_.size());
  }
}

void ObjectsRegistration::identify_on_free_points() {
  const auto t0 = Clock::now();
  measured_.clear();
  measured_point_.clear();
  for (std::size_t p = 0; p < points_.size(); ++p) {
    if (point_taken_[p]) continue;
    measured_.push_back(points_[p].point_left);
    measured_point_.push_back(static_cast<int>(p));
  }
  for (Object& o : objects_) {
    if (o.done) continue;
    const Identification id = o.identifier.identify(measured_);
    o.id_status = id.status;
    o.id_size = id.markers;
    o.id_rms = id.fit_rms_mm;
    o.id_pose = id.pose;
    o.id_points = 0;
    const auto add_assignment = [&] {
      const auto a = o.identifier.assignment();
      for (std::size_t k = 0; k < a.size(); ++k)
        if (a[k] >= 0) o.id_points |= bit(measured_point_[k]);
    };
    if (id.status == IdentificationStatus::identified) add_assignment();
    if (id.status == IdentificationStatus::ambiguous) {
      // Every equally good reading holds its points; too many to keep: all of them.
      const int n = o.identifier.candidate_count();
      if (n == 0) o.id_points = ~std::uint64_t{0};
      for (int c = 0; c < n; ++c) {
        o.identifier.choose_candidate(c);
        add_assignment();
      }
    }
  }
  timings_.identify += ms_since(t0);
}

bool ObjectsRegistration::refine_identified(Object& o) {
  // As Registration::full: refine on the identified stereo points, verify that
  // they reproject onto their detections, re-admit every marker with a free
  // detection on its projection, refine again.
  o.observations.clear();
  o.observed_marker.clear();
  const auto assignment = o.identifier.assignment();
  for (std::size_t k = 0; k < assignment.size() && k < measured_point_.size(); ++k) {
    if (assignment[k] < 0) continue;
    const StereoMarker& p = points_[static_cast<std::size_t>(measured_point_[k])];
    o.observations.push_back(
        {o.layout.markers[static_cast<std::size_t>(assignment[k])].centre, p.px_left, p.px_right, true, true});
    o.observed_marker.push_back(assignment[k]);
  }
  const std::size_t identified = o.observations.size();
  const RefinedPose first = refine_pose(pair_, o.observations, o.id_pose);
  const PoseStatus kept_status = o.estimate.status;
  o.estimate.identified_markers = static_cast<int>(identified);
  o.estimate.identified_rms_px = first.rms_px;
  o.estimate.stereo_points = static_cast<int>(points_.size());
  const auto fail = [&] {
    o.observations.clear();
    o.observed_marker.clear();
    if (kept_status != PoseStatus::uncertain) o.estimate.status = PoseStatus::not_found;
    return false;
  };
  if (first.rms_px > config_.accept_rms_px) return fail();
  o.observations.clear();
  o.observed_marker.clear();
  scratch_left_.assign(taken_left_.begin(), taken_left_.end());
  scratch_right_.assign(taken_right_.begin(), taken_right_.end());
  readmit_markers(pair_, o.layout, left_, right_, first.pose, config_.inlier_px, scratch_left_, scratch_right_,
                  o.observations, o.observed_marker);
  if (o.observations.size() < identified) return fail();  // the pose does not explain its own markers
  const RefinedPose r = refine_pose(pair_, o.observations, first.pose);
  if (r.rms_px > config_.accept_rms_px) return fail();
  conclude_pose(pair_, o.layout, config_, o.observations, r, o.estimate);
  o.estimate.tracked = false;
  return o.estimate.status == PoseStatus::ok;
}

void ObjectsRegistration::take_identified() {
  // The re-admission flagged this object's detections on top of those already
  // taken; a stereo point with either of its detections taken is gone too.
  taken_left_.assign(scratch_left_.begin(), scratch_left_.end());
  taken_right_.assign(scratch_right_.begin(), scratch_right_.end());
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const StereoMarker& s = points_[p];
    if (taken_left_[static_cast<std::size_t>(free_left_index_[static_cast<std::size_t>(s.left)])] ||
        taken_right_[static_cast<std::size_t>(free_right_index_[static_cast<std::size_t>(s.right)])])
      point_taken_[p] = 1;
  }
}

}  // namespace fabmark::registration
