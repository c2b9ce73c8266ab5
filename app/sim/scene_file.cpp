// SPDX-License-Identifier: MIT
#include "app/sim/scene_file.hpp"

#include <opencv2/core.hpp>

#include "app/geometry/mesh_io.hpp"
#include "app/geometry/primitives.hpp"
#include "app/markers/paper_objects.hpp"
#include "app/rig/yaml_file.hpp"
#include "app/sim/default_scene.hpp"
#include "platform/atomic_file.hpp"

namespace fabmark::sim {
namespace {

// Where the bunny lives relative to the source tree (set by CMake for the build tree).
#ifndef FABMARK_DATA_DIR
#define FABMARK_DATA_DIR "tests/data"
#endif

geometry::RigidTransform default_pose(const rig::VirtualWorld& rig) {
  geometry::RigidTransform p;
  // Apex up (-y in the camera frame) and leaning towards the cameras by 0.5 rad, so
  // the IR pair looks onto the lateral surface (6-7 markers of a 17-marker layout
  // in view), the cone's centre of volume at the working centre.
  p.R = geometry::rotation_from_axis_angle(Eigen::Vector3d(M_PI / 2 + 0.5, 0, 0)) *
        geometry::rotation_from_axis_angle(Eigen::Vector3d(0, 0, -0.6));
  p.t = rig.working_centre_left - p.R * Eigen::Vector3d(0, 0, 35);
  return p;
}

Status read_vector(const cv::FileNode& node, const char* key, const std::string& path, Eigen::Vector3d& out) {
  const cv::FileNode n = node[key];
  if (n.empty()) return Status::ok();
  if (!n.isSeq() || n.size() != 3) {
    return Status::error(ErrorCode::parse_error, "%s: key 'trajectory/%s': expected [x, y, z]", path.c_str(), key);
  }
  for (int i = 0; i < 3; ++i) {
    if (!n[i].isReal() && !n[i].isInt()) {
      return Status::error(ErrorCode::parse_error, "%s: key 'trajectory/%s': element %d is not a number", path.c_str(),
                           key, i);
    }
    out(i) = static_cast<double>(n[i]);
  }
  return Status::ok();
}

}  // namespace

Result<geometry::TriangleMesh> load_object(const std::string& name) {
  if (name == "cone") return geometry::make_cone();
  if (name == "ball") return geometry::make_ball();
  if (name == "cylinder") return geometry::make_cylinder();
  if (name == "cube") return geometry::make_cube();
  // The paper's bunny (127 x 99 x 126 mm, axes matched to the box), made the way
  // the marker tools make it, so layouts and renders agree.
  if (name == "bunny") return markers::make_paper_bunny(std::string(FABMARK_DATA_DIR) + "/bunny.ply");
  return geometry::read_mesh(name);
}

Result<Scene> default_scene(const rig::VirtualWorld& rig) {
  Scene s;
  s.mesh = geometry::make_cone();
  s.layout = cone_test_layout(s.mesh);
  s.trajectory.centre = default_pose(rig);
  return s;
}

Result<Scene> read_scene(const std::string& path, const rig::VirtualWorld& rig) {
  cv::FileStorage fs;
  FABMARK_TRY(yaml::open_yaml(path, 1 << 20, fs));
  Scene s;
  const cv::FileNode obj = fs["object"];
  if (!obj.empty()) {
    if (!obj.isString())
      return Status::error(ErrorCode::parse_error, "%s: key 'object': expected a name or a path", path.c_str());
    s.object = static_cast<std::string>(obj);
  }
  auto mesh = load_object(s.object);
  if (!mesh) {
    Status st = mesh.status();
    return st.prefix("%s: key 'object': ", path.c_str());
  }
  s.mesh = std::move(*mesh);
  if (s.object == "cone") s.layout = cone_test_layout(s.mesh);
  const cv::FileNode app = fs["appearance"];
  if (!app.empty() && (!app.isString() || !markers::parse_appearance(static_cast<std::string>(app), s.appearance))) {
    return Status::error(ErrorCode::parse_error, "%s: key 'appearance': expected naive, smoothing or covering",
                         path.c_str());
  }
  s.trajectory.centre = default_pose(rig);
  const cv::FileNode tr = fs["trajectory"];
  if (!tr.empty()) {
    Eigen::Vector3d rot = geometry::axis_angle_from_rotation(s.trajectory.centre.R);
    FABMARK_TRY(read_vector(tr, "centre_t", path, s.trajectory.centre.t));
    FABMARK_TRY(read_vector(tr, "centre_rotation", path, rot));
    s.trajectory.centre.R = geometry::rotation_from_axis_angle(rot);
    FABMARK_TRY(read_vector(tr, "amplitude_mm", path, s.trajectory.amplitude_mm));
    for (const char* key : {"period_s", "spin_rad_per_s", "wobble_rad"}) {
      const cv::FileNode n = tr[key];
      if (n.empty()) continue;
      if (!n.isReal() && !n.isInt()) {
        return Status::error(ErrorCode::parse_error, "%s: key 'trajectory/%s': expected a number", path.c_str(), key);
      }
      const double v = static_cast<double>(n);
      if (std::string(key) == "period_s") {
        if (!(v > 0))
          return Status::error(ErrorCode::out_of_range, "%s: key 'trajectory/period_s': must be > 0", path.c_str());
        s.trajectory.period_s = v;
      } else if (std::string(key) == "spin_rad_per_s") {
        s.trajectory.spin_rad_per_s = v;
      } else {
        s.trajectory.wobble_rad = v;
      }
    }
  }
  return s;
}

}  // namespace fabmark::sim
