// SPDX-License-Identifier: MIT
#include "app/sim/calibration_rig.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fabmark::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d rotation(double ax_deg, double ay_deg, double az_deg) {
  return (Eigen::AngleAxisd(az_deg * kDeg, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ax_deg * kDeg, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(ay_deg * kDeg, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

// Every inner corner at least half a square inside the image: the detector needs
// the whole grid, and a person watching the live view keeps it there.
bool corners_inside(const ChessboardTarget& board, const geometry::RigidTransform& board_to_cam,
                    const geometry::PinholeCamera& cam) {
  const double margin = 0.5 * board.square_mm * cam.fx / std::max(1.0, board_to_cam.t.z());
  for (int j = 0; j < board.rows; ++j) {
    for (int i = 0; i < board.columns; ++i) {
      const auto p = cam.project(board_to_cam.apply(Eigen::Vector3d(i * board.square_mm, j * board.square_mm, 0)));
      if (!p || !cam.contains(*p, margin)) return false;
    }
  }
  return true;
}

geometry::RigidTransform held_at(const ChessboardTarget& board, const Eigen::Matrix3d& R,
                                 const Eigen::Vector3d& centre) {
  return {R, centre - R * board.centre()};
}

geometry::RigidTransform blend(const geometry::RigidTransform& a, const geometry::RigidTransform& b, double u) {
  const double s = u * u * (3 - 2 * u);  // smoothstep: a hand starts and stops gently
  const Eigen::Quaterniond qa(a.R), qb(b.R);
  return {qa.slerp(s, qb).toRotationMatrix(), a.t + s * (b.t - a.t)};
}

}  // namespace

VirtualOperator::VirtualOperator(const rig::VirtualWorld& world, const ChessboardTarget& board, std::uint64_t seed)
    : board_(board), tremor_phase_(static_cast<double>(seed % 997) * 0.37) {
  // The board faces the IR pair's midpoint from the working centre, image-up kept.
  const Eigen::Vector3d w = world.working_centre_left;
  const Eigen::Vector3d right_centre = -(world.ir.right_from_left.R.transpose() * world.ir.right_from_left.t);
  const Eigen::Vector3d z = (w - 0.5 * right_centre).normalized();
  const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - z * z.x()).normalized();
  Eigen::Matrix3d face;
  face.col(0) = x;
  face.col(1) = z.cross(x);
  face.col(2) = z;
  // Waving: positions over a 3 x 3 grid at two depths, tilts up to 30 degrees about
  // both axes and rolls of 10 (Zhang needs non-parallel boards; the corners need to
  // reach every part of each image), kept only where both IR cameras see the grid.
  const double tilts[][2] = {{0, 0}, {25, 0}, {-25, 0}, {0, 30}, {0, -30}, {20, 20}, {-20, -20}, {20, -25}, {-20, 25}};
  const double rolls[] = {0, 10, -10};
  const double scale = board.square_mm * board.columns / 180.0;  // offsets grow with the board
  for (int i = 0; i < 36 && wave_.size() < 24; ++i) {
    const int cell = (i * 4) % 9;
    const double dx = (cell % 3 - 1) * 55.0 * scale, dy = (cell / 3 - 1) * 40.0 * scale;
    const double dz = (i % 2 == 0 ? -40.0 : 50.0) * scale;
    const auto& t = tilts[(i * 5 + i / 9) % 9];
    const Eigen::Matrix3d R = face * rotation(t[0], t[1], rolls[i % 3]);
    const auto pose = held_at(board, R, w + face * Eigen::Vector3d(dx, dy, dz));
    if (!corners_inside(board, pose, world.ir.left) ||
        !corners_inside(board, world.ir.right_from_left * pose, world.ir.right))
      continue;
    wave_.push_back(pose);
  }
  // The white surface faces the RGB camera at the reference distance; holds for the
  // projector are within the RGB camera's view, tilted so the projector's Zhang fit
  // sees non-parallel planes.
  const geometry::RigidTransform left_from_rgb = world.rgb_from_left.inverse();
  surface_ = left_from_rgb * geometry::RigidTransform{Eigen::Matrix3d::Identity(),
                                                      Eigen::Vector3d(0, 0, world.radiometry.reference_distance_mm)};
  on_surface_ = held_at(board, surface_.R, surface_.t - surface_.R * Eigen::Vector3d(0, 0, 1.0));
  const double holds[][5] = {{0, 0, 0, 0, 0},      {20, 0, 5, 30, 15},   {-15, 20, -5, -30, -15},
                             {0, -22, 0, 25, -20}, {18, 18, 8, -25, 20}, {-20, -15, -8, 0, 0}};
  for (const auto& h : holds) {
    const Eigen::Matrix3d R = surface_.R * rotation(h[0], h[1], h[2]);
    const Eigen::Vector3d centre = surface_.t + surface_.R * Eigen::Vector3d(h[3] * scale, h[4] * scale, -80);
    const auto pose = held_at(board, R, centre);
    if (!corners_inside(board, world.rgb_from_left * pose, world.rgb)) continue;
    hold_.push_back(pose);
  }
}

void VirtualOperator::ask(OperatorTask task, int index, double now_s) {
  from_ = board_at(now_s);
  task_ = task;
  index_ = index;
  start_s_ = now_s;
}

std::optional<geometry::RigidTransform> VirtualOperator::board_at(double t_s) const {
  const double e = std::max(0.0, t_s - start_s_);
  std::optional<geometry::RigidTransform> target;
  double u = 1;
  switch (task_) {
    case OperatorTask::idle:
    case OperatorTask::clear_surface: return std::nullopt;
    case OperatorTask::wave_board: {
      if (wave_.empty()) return std::nullopt;
      const double period = kMoveS + kHoldS;
      const auto n = static_cast<std::size_t>(e / period);
      const double in = e - static_cast<double>(n) * period;
      target = wave_[n % wave_.size()];
      const std::optional<geometry::RigidTransform> from =
          n == 0 ? from_ : std::optional<geometry::RigidTransform>(wave_[(n - 1) % wave_.size()]);
      if (!from) return target;
      return blend(*from, *target, std::min(1.0, in / kMoveS));
    }
    case OperatorTask::hold_board:
      if (hold_.empty()) return std::nullopt;
      target = hold_[static_cast<std::size_t>(index_) % hold_.size()];
      break;
    case OperatorTask::board_on_surface: target = on_surface_; break;
  }
  u = std::min(1.0, e / kMoveS);
  return from_ ? blend(*from_, *target, u) : target;
}

BoardScene VirtualOperator::scene_at(double t_s) const {
  BoardScene s;
  s.board_to_left = board_at(t_s);
  if (s.board_to_left) {
    // A steady hand: 0.05 mm and 0.01 degrees of tremor at 4-5 Hz.
    const double a = 2 * M_PI * 4.3 * t_s + tremor_phase_, b = 2 * M_PI * 3.1 * t_s + 1.7 * tremor_phase_;
    s.board_to_left->t += Eigen::Vector3d(0.05 * std::sin(a), 0.05 * std::cos(b), 0.03 * std::sin(a + b));
    s.board_to_left->R = rotation(0.01 * std::sin(b), 0.01 * std::cos(a), 0) * s.board_to_left->R;
  }
  if (task_ == OperatorTask::board_on_surface || task_ == OperatorTask::clear_surface) s.wall_to_left = surface_;
  return s;
}

// ---- devices ---------------------------------------------------------------

class CalibrationRig::Strobe final : public hal::Strobe {
 public:
  explicit Strobe(const CalibrationClock& clock) : clock_(clock) {}
  Status arm(const hal::StrobePulse&) override {
    lit_ = true;  // the illuminators follow every triggered exposure from now on
    last_ = clock_.at(clock_.frame + 1);
    return Status::ok();
  }
  Status fire(const hal::StrobePulse&) override {
    last_ = clock_.at(clock_.frame);
    return Status::ok();
  }
  [[nodiscard]] MonoNs last_pulse_ns() const override { return last_; }
  [[nodiscard]] bool lit() const noexcept { return lit_; }

 private:
  const CalibrationClock& clock_;
  bool lit_ = false;
  MonoNs last_ = 0;
};

class CalibrationRig::Projector final : public hal::Projector {
 public:
  Projector(const geometry::PinholeCamera& p, CalibrationClock& clock) : clock_(clock) {
    mode_ = {p.width, p.height, 1.0 / clock.interval_s};
    for (auto& b : buffers_) b = cv::Mat(p.height, p.width, CV_8UC4, cv::Scalar(0, 0, 0, 255));
  }
  [[nodiscard]] hal::DisplayMode mode() const override { return mode_; }
  Result<hal::BackBuffer> acquire() override {
    if (queued_ >= 0)
      return Status::error(ErrorCode::busy, "virtual projector: a flip is pending; wait_vblank() first");
    const int i = 1 - front_;
    cv::Mat& m = buffers_[static_cast<std::size_t>(i)];
    return hal::BackBuffer{std::span<std::byte>(reinterpret_cast<std::byte*>(m.data), m.total() * m.elemSize()), m.cols,
                           m.rows, static_cast<int>(m.step), i};
  }
  Status present(const hal::BackBuffer& b) override {
    if (b.index != 1 - front_)
      return Status::error(ErrorCode::invalid_argument, "virtual projector: buffer %d is not the back buffer", b.index);
    queued_ = b.index;
    return Status::ok();
  }
  Status wait_vblank(MonoNs) override {
    // Time passes to the next vblank; the queued frame is on screen from then on.
    clock_.frame += 1;
    if (queued_ >= 0) front_ = queued_;
    queued_ = -1;
    last_vblank_ = clock_.at(clock_.frame);
    return Status::ok();
  }
  [[nodiscard]] MonoNs last_vblank_ns() const override { return last_vblank_; }
  [[nodiscard]] const cv::Mat& front() const noexcept { return buffers_[static_cast<std::size_t>(front_)]; }

 private:
  CalibrationClock& clock_;
  hal::DisplayMode mode_;
  std::array<cv::Mat, 2> buffers_;
  int front_ = 0, queued_ = -1;
  MonoNs last_vblank_ = 0;
};

class CalibrationRig::Camera final : public hal::Camera {
 public:
  Camera(CalibrationRig& rig, int id, const geometry::PinholeCamera& cam, const geometry::RigidTransform& from_left,
         std::optional<RgbCapture> rgb, std::uint64_t seed)
      : rig_(rig),
        id_(id),
        rays_(cam),
        from_left_(from_left),
        imager_(rig.world_, from_left),
        rgb_(std::move(rgb)),
        seed_(seed) {
    // The chessboard is laser-printed paper and the white surface matte card: no
    // gloss, and not the object's printer (those are the printed object's).
    imager_.set_matte();
    if (rgb_) rgb_->set_matte_unprinted();
    const bool colour = rgb_.has_value();
    const bool ten_bit = !colour && rig.world_.ir_sensor.bits == 10;
    format_ = colour ? hal::PixelFormat::rgb24 : ten_bit ? hal::PixelFormat::y10 : hal::PixelFormat::grey;
    mode_ = {cam.width, cam.height, format_, rig.clock_.interval_s};
    slots_ = FrameSlots(3, cam.height, cam.width, colour ? CV_8UC3 : ten_bit ? CV_16UC1 : CV_8UC1);
  }
  [[nodiscard]] hal::CameraMode mode() const override { return mode_; }
  Status start() override {
    streaming_ = true;
    return Status::ok();
  }
  Status stop() override {
    streaming_ = false;
    return Status::ok();
  }
  Result<hal::FrameView> wait(MonoNs) override {
    static constexpr const char* kNames[] = {"virtual ir_left", "virtual ir_right", "virtual rgb"};
    if (!streaming_) return Status::error(ErrorCode::invalid_argument, "%s: wait() before start()", kNames[id_]);
    const auto slot = slots_.free_slot(kNames[id_]);
    if (!slot) return slot.status();
    CalibrationClock& clock = rig_.clock_;
    // Cameras share one trigger: a camera read after another sees the same exposure,
    // one read again sees the next; frames it did not read are gone (a drained queue).
    const std::int64_t k = std::max(last_ + 1, clock.frame);
    clock.frame = std::max(clock.frame, k);
    last_ = k;
    render_board_scene(rig_.person_.board(), rig_.person_.scene_at(clock.seconds(k)), rays_, from_left_, surface_);
    cv::Mat& out = slots_.image(*slot);
    if (rgb_) {
      cv::cvtColor(rig_.projector_->front(), projector_rgb_, cv::COLOR_BGRA2RGB);  // XRGB8888: B, G, R, X in memory
      RgbCaptureStats stats;
      FABMARK_TRY(rgb_->capture(surface_, Eigen::Vector3f::Ones(), projector_rgb_, out, stats));
    } else {
      imager_.expose(surface_, rays_, rig_.strobe_->lit(), seed_ + static_cast<std::uint64_t>(k) * 3 + id_, out);
    }
    return slots_.hand_out(*slot, format_, clock.at(k), sequence_++);
  }
  void release(const hal::FrameView& frame) override { slots_.release(frame); }

 private:
  CalibrationRig& rig_;
  int id_;
  render::SurfaceRenderer rays_;
  geometry::RigidTransform from_left_;
  IrImager imager_;
  std::optional<RgbCapture> rgb_;
  std::uint64_t seed_;
  hal::PixelFormat format_ = hal::PixelFormat::grey;
  hal::CameraMode mode_;
  FrameSlots slots_;
  render::SurfaceBuffer surface_;
  cv::Mat projector_rgb_;
  std::int64_t last_ = -1;
  std::uint32_t sequence_ = 0;
  bool streaming_ = false;
};

CalibrationRig::CalibrationRig(const rig::VirtualWorld& world, const ChessboardTarget& board, double frame_rate_hz,
                               std::uint64_t seed)
    : world_(world), person_(world_, board, seed) {
  clock_.interval_s = 1.0 / frame_rate_hz;
  clock_.base_ns = monotonic_now_ns();
}

CalibrationRig::~CalibrationRig() = default;

Result<std::unique_ptr<CalibrationRig>> CalibrationRig::create(const rig::VirtualWorld& world,
                                                               const ChessboardTarget& board, double frame_rate_hz,
                                                               std::uint64_t seed) {
  if (!(frame_rate_hz > 0 && frame_rate_hz <= 1000))
    return Status::error(ErrorCode::invalid_argument, "virtual calibration rig: frame rate %.3g Hz outside (0, 1000]",
                         frame_rate_hz);
  std::unique_ptr<CalibrationRig> r(new CalibrationRig(world, board, frame_rate_hz, seed));
  if (r->person_.wave_poses() < 6)
    return Status::error(ErrorCode::invalid_argument,
                         "virtual calibration rig: a %dx%d board of %.1f mm squares fits both IR views at only %zu "
                         "poses (6 needed): use a smaller board",
                         board.columns, board.rows, board.square_mm, r->person_.wave_poses());
  auto capture = RgbCapture::create(r->world_, seed + 101);
  if (!capture) return capture.status();
  r->strobe_ = std::make_unique<Strobe>(r->clock_);
  r->projector_ = std::make_unique<Projector>(r->world_.projector, r->clock_);
  r->left_ = std::make_unique<Camera>(*r, 0, r->world_.ir.left, geometry::RigidTransform{}, std::nullopt, seed + 1);
  r->right_ = std::make_unique<Camera>(*r, 1, r->world_.ir.right, r->world_.ir.right_from_left, std::nullopt, seed + 2);
  r->rgb_ = std::make_unique<Camera>(*r, 2, r->world_.rgb, r->world_.rgb_from_left, std::move(*capture), seed + 3);
  return r;
}

hal::Rig CalibrationRig::rig() noexcept {
  return hal::Rig{left_.get(), right_.get(), rgb_.get(), strobe_.get(), projector_.get()};
}

}  // namespace fabmark::sim
