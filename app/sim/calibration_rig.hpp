// SPDX-License-Identifier: MIT
// The virtual rig as `fabmark calibrate rig` sees it: the three cameras, the
// strobe and the projector behind the HAL, looking at a chessboard that a virtual
// person holds (and, for the radiometric step, a white surface). The person does
// what the calibration asks (VirtualOperator::ask): waves the board through the
// poses a person would use, holds it still for the projector's Gray code, lays it
// flat on the white surface, takes it away. Time is virtual: each frame is a step
// of the camera's frame interval, taken when a camera is read or a vblank is
// waited for, so a run is deterministic for a seed and needs no real-time speed.
// The world's truth renders here; the calibration only sees frames.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "app/rig/virtual_world.hpp"
#include "app/sim/board_scene.hpp"
#include "app/sim/frame_slots.hpp"
#include "app/sim/ir_imager.hpp"
#include "app/sim/rgb_capture.hpp"
#include "hal/rig.hpp"

namespace fabmark::sim {

enum class OperatorTask : std::uint8_t {
  idle,              // no board in view
  wave_board,        // move the board through varied poses, pausing at each
  hold_board,        // hold the board still at projector pose `index`
  board_on_surface,  // the white surface in place, the board flat on it
  clear_surface,     // the white surface alone
};

class VirtualOperator {
 public:
  VirtualOperator(const rig::VirtualWorld& world, const ChessboardTarget& board, std::uint64_t seed);
  // The person starts on `task` at scene time `now_s` (from wherever the board is).
  void ask(OperatorTask task, int index, double now_s);
  [[nodiscard]] BoardScene scene_at(double t_s) const;
  [[nodiscard]] const ChessboardTarget& board() const noexcept { return board_; }
  [[nodiscard]] std::size_t wave_poses() const noexcept { return wave_.size(); }
  [[nodiscard]] std::size_t hold_poses() const noexcept { return hold_.size(); }
  // The white surface's pose: facing the RGB camera at the world's reference distance.
  [[nodiscard]] const geometry::RigidTransform& surface() const noexcept { return surface_; }

  static constexpr double kMoveS = 0.6;  // a move between poses
  static constexpr double kHoldS = 1.2;  // a pause while waving

 private:
  [[nodiscard]] std::optional<geometry::RigidTransform> board_at(double t_s) const;
  ChessboardTarget board_;
  std::vector<geometry::RigidTransform> wave_, hold_;
  geometry::RigidTransform surface_, on_surface_;
  OperatorTask task_ = OperatorTask::idle;
  int index_ = 0;
  double start_s_ = 0;
  std::optional<geometry::RigidTransform> from_;
  double tremor_phase_ = 0;
};

// Virtual time shared by the devices: a frame index on the cameras' grid.
struct CalibrationClock {
  std::int64_t frame = 0;  // the latest frame any device reached
  double interval_s = 0.1;
  MonoNs base_ns = 0;
  [[nodiscard]] MonoNs at(std::int64_t k) const noexcept {
    return base_ns + static_cast<MonoNs>(static_cast<double>(k) * interval_s * 1e9);
  }
  [[nodiscard]] double seconds(std::int64_t k) const noexcept { return static_cast<double>(k) * interval_s; }
};

class CalibrationRig {
 public:
  // `frame_rate_hz`: the cameras' rate during calibration (also the projector's).
  static Result<std::unique_ptr<CalibrationRig>> create(const rig::VirtualWorld& world, const ChessboardTarget& board,
                                                        double frame_rate_hz, std::uint64_t seed);
  ~CalibrationRig();
  CalibrationRig(const CalibrationRig&) = delete;
  CalibrationRig& operator=(const CalibrationRig&) = delete;

  [[nodiscard]] hal::Rig rig() noexcept;
  VirtualOperator& person() noexcept { return person_; }
  [[nodiscard]] double now_s() const noexcept { return clock_.seconds(clock_.frame); }
  [[nodiscard]] const rig::VirtualWorld& world() const noexcept { return world_; }

  class Camera;
  class Projector;
  class Strobe;

 private:
  CalibrationRig(const rig::VirtualWorld& world, const ChessboardTarget& board, double frame_rate_hz,
                 std::uint64_t seed);
  rig::VirtualWorld world_;
  VirtualOperator person_;
  CalibrationClock clock_;
  std::unique_ptr<Strobe> strobe_;
  std::unique_ptr<Projector> projector_;
  std::unique_ptr<Camera> left_, right_, rgb_;
};

}  // namespace fabmark::sim
