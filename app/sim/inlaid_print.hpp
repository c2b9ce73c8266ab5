// SPDX-License-Identifier: MIT
// The dual-extrusion print read back (fabmark export --printer dual-fdm): the grey
// inlays sunk under a white cover (paper section 3.2.1, covering), seen through
// that cover. A point of the outer surface looks dark where an inlay lies under it,
// and the layer scatters: the inlay's outline is seen blurred by a Gaussian whose
// width grows with the cover's thickness, far more in the visible band than in the
// IR one. The numbers are the virtual rig's own covering optics
// (render::AppearanceOptics::of(covering): 0.45 and 0.88 of the white's reflectance,
// blur 0.03 s and 0.10 s), stated for the paper-scale 12 mm marker under the
// export's default 0.4 mm cover and scaled here with the cover the files hold:
// light crossing a scattering layer twice spreads in proportion to its thickness.
// So the re-imported pair looks like the analytic covering object it was made from.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "app/geometry/bvh.hpp"
#include "app/geometry/mesh.hpp"
#include "platform/status.hpp"

namespace fabmark::sim {

struct InlayOptics {
  double cover_mm = 0.4;  // the white layer over the inlays' tops
  double ir_reflectance = 0.45, visible_reflectance = 0.88;
  double ir_blur_mm = 0.36, visible_blur_mm = 1.2;  // Gaussian sigma on the surface
  // The virtual rig's covering optics for a cover of `cover_mm` (above).
  static InlayOptics covering(double cover_mm);
};

class InlaidPrint {
 public:
  // `outer`: the white body's outer surface (what a camera sees; its triangles'
  // normals point out), of which only each triangle's frame is kept; `inlays`:
  // the grey bodies, kept.
  static Result<std::unique_ptr<InlaidPrint>> create(const geometry::TriangleMesh& outer, geometry::TriangleMesh inlays,
                                                     const InlayOptics& optics);
  InlaidPrint(const InlaidPrint&) = delete;
  InlaidPrint& operator=(const InlaidPrint&) = delete;

  // Reflectance (1 = the white) at `p` on the outer surface's triangle `triangle`,
  // in the IR band and in the visible one.
  [[nodiscard]] Eigen::Vector2f reflectance(const Eigen::Vector3f& p, std::size_t triangle) const noexcept;
  [[nodiscard]] const InlayOptics& optics() const noexcept { return optics_; }

 private:
  // An outer triangle's unit normal n and two unit tangents u, v (n x u).
  struct Frame {
    Eigen::Vector3f n, u, v;
  };
  InlaidPrint(const geometry::TriangleMesh& outer, geometry::TriangleMesh inlays, const InlayOptics& optics);
  // The Gaussian-weighted share of the surface around p (sigma along the frame's
  // tangent plane) that has an inlay under it.
  [[nodiscard]] float covered_share(const Eigen::Vector3f& p, const Frame& f, float sigma) const noexcept;

  geometry::TriangleMesh inlays_;
  geometry::Bvh inlay_bvh_;
  InlayOptics optics_;
  std::vector<Frame> frames_;  // per outer triangle
  float reach_ = 0;            // beyond this distance from every inlay the surface is white
};

// The pair `fabmark export --printer dual-fdm` writes, from its white body's path
// (NAME_white.stl; the inlays are NAME_inlays.stl beside it): the white body's
// outer surface (its triangles less the cavities the inlays fill) and the cover
// measured as the inlays' least distance to it.
struct DualBodies {
  geometry::TriangleMesh outer, inlays;
  double cover_mm = 0;
};
Result<DualBodies> read_dual_bodies(const std::string& white_path);

}  // namespace fabmark::sim
