// SPDX-License-Identifier: MIT
// The calibration scene of the virtual rig: a printed chessboard held by a person,
// and the white surface the radiometric calibration projects onto (paper section
// 3, "Overview": Zhang's chessboard for the cameras, five uniform images on a white
// surface for V and E). Rendered analytically into a render::SurfaceBuffer, so the IR
// imager and the RGB capture light it exactly as they light the object.
#pragma once

#include <optional>

#include "app/geometry/rigid_transform.hpp"
#include "app/render/surface_buffer.hpp"
#include "app/render/surface_renderer.hpp"

namespace fabmark::sim {

struct ChessboardTarget {
  int columns = 9;  // inner corners per row (10 squares)
  int rows = 7;     // rows of inner corners (8 squares)
  double square_mm = 20;
  double margin_mm = 20;  // white paper beyond the outer squares
  // Laser toner on matte paper: the toner's carbon absorbs the visible and the
  // near-IR alike; paper reflects ~85 % of both.
  float black_visible = 0.05f, white_visible = 0.85f;
  float black_ir = 0.07f, white_ir = 0.85f;
  // Board frame (board.hpp): inner corner (i, j) at (i * square, j * square, 0);
  // the printed face looks along -z.
  [[nodiscard]] Eigen::Vector3d centre() const noexcept {
    return {0.5 * (columns - 1) * square_mm, 0.5 * (rows - 1) * square_mm, 0};
  }
};

struct BoardScene {
  std::optional<geometry::RigidTransform> board_to_left;  // board frame -> IR-left
  std::optional<geometry::RigidTransform> wall_to_left;   // white surface (plane z = 0, face along -z) -> IR-left
  float wall_albedo = 0.9f;                               // matte white (both bands)
};

// What a camera (its rays from `rays`, its pose X_cam = camera_from_left X_left)
// sees of the scene. Board albedo is the area fraction of toner in each pixel's
// footprint (4 x 4 samples through the local pixel-to-board Jacobian), so square
// edges are integrated as a sensor integrates them. `out` is resized on first use.
void render_board_scene(const ChessboardTarget& board, const BoardScene& scene, const render::SurfaceRenderer& rays,
                        const geometry::RigidTransform& camera_from_left, render::SurfaceBuffer& out);

}  // namespace fabmark::sim
