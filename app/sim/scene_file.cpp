// SPDX-License-Identifier: MIT
#include "app/sim/scene_file.hpp"

#include <opencv2/core.hpp>

#include "app/geometry/mesh_io.hpp"
#include "app/geometry/primitives.hpp"
#include "app/markers/paper_objects.hpp"
#include "app/rig/yaml_file.hpp"
#include "app/sim/default_scene.hpp"
#include "platform/atomic_file.hpp"
#include "platform/data_file.hpp"

namespace fabmark::sim {
namespace {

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

using T = yaml::KeyType;

constexpr yaml::Key kKeys[] = {
    {"object",
     T::text,
     {},
     "`cone`",
     "`cone`, `ball`, `cylinder`, `cube`, `bunny` or a mesh file (.ply, .obj, .stl); the cone carries its 17-marker "
     "test layout, the others none"},
    {"appearance", T::text, {}, "`naive`", "the printed markers: `naive`, `smoothing` or `covering`"},
    {"trajectory", T::map, {}, "still at the default pose", "how the object moves (`app/sim/trajectory.hpp`)"},
    {"trajectory/centre_t",
     T::vector3,
     {-5000, 5000},
     "the working volume's centre",
     "the motion's centre, mm in the IR-left camera's frame"},
    {"trajectory/centre_rotation",
     T::vector3,
     {-7, 7},
     "apex up, leaning 0.5 rad towards the cameras",
     "the orientation at the centre, axis-angle, rad"},
    {"trajectory/amplitude_mm", T::vector3, {0, 1000}, "[0, 0, 0]", "sinusoidal sway per axis, mm"},
    {"trajectory/period_s", T::number, {0.01, 3600}, "8", "the sway's and the wobble's period, s"},
    {"trajectory/spin_rad_per_s", T::number, {-100, 100}, "0", "spin about the model's z axis, rad/s"},
    {"trajectory/wobble_rad", T::number, {-1.6, 1.6}, "0", "tilt about the camera's x axis over the period, rad"},
    {"occluder",
     T::map,
     {},
     "none",
     "a hand in the way: a capsule between the rig and the object (`app/sim/occluder.hpp`)"},
    {"occluder/from",
     T::vector3,
     {-5000, 5000},
     "required",
     "one end of the capsule's axis at t = 0, mm, IR-left frame"},
    {"occluder/to", T::vector3, {-5000, 5000}, "required", "the axis's other end at t = 0, mm, IR-left frame"},
    {"occluder/radius_mm", T::number, {1, 200}, "18", "the capsule's radius, mm (a forearm 25-35, a finger 8-10)"},
    {"occluder/sweep_mm", T::vector3, {-1000, 1000}, "[0, 0, 0]", "sinusoidal offset's amplitude per axis, mm"},
    {"occluder/period_s", T::number, {0.01, 3600}, "4", "the sweep's period, s"},
};

const yaml::Key& key(std::string_view path) { return yaml::key_at(kKeys, path); }

// A 3-vector of the schema's key; unchanged when absent.
Status read_vector(const yaml::Fields& f, std::string_view path, Eigen::Vector3d& out) {
  std::array<double, 3> v{out.x(), out.y(), out.z()};
  FABMARK_TRY(f.vector3(key(path), v));
  out = Eigen::Vector3d(v[0], v[1], v[2]);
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
  if (name == "bunny") return markers::make_paper_bunny(data_file("bunny.ply"));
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
  const yaml::Fields f(path, fs.root(), "");
  FABMARK_TRY(f.only_keys(yaml::keys_under(kKeys, "")));
  Scene s;
  FABMARK_TRY(f.text("object", s.object));
  auto mesh = load_object(s.object);
  if (!mesh) return f.error(mesh.status().code(), "object", "%s", mesh.status().c_str());
  s.mesh = std::move(*mesh);
  if (s.object == "cone") s.layout = cone_test_layout(s.mesh);
  std::string appearance = "naive";
  FABMARK_TRY(f.text("appearance", appearance));
  if (!markers::parse_appearance(appearance, s.appearance))
    return f.error(ErrorCode::invalid_argument, "appearance", "'%s': expected naive, smoothing or covering",
                   appearance.c_str());
  s.trajectory.centre = default_pose(rig);
  if (f.has("trajectory")) {
    const yaml::Fields tr = f.child("trajectory");
    FABMARK_TRY(tr.only_keys(yaml::keys_under(kKeys, "trajectory/")));
    Eigen::Vector3d rot = geometry::axis_angle_from_rotation(s.trajectory.centre.R);
    FABMARK_TRY(read_vector(tr, "trajectory/centre_t", s.trajectory.centre.t));
    FABMARK_TRY(read_vector(tr, "trajectory/centre_rotation", rot));
    s.trajectory.centre.R = geometry::rotation_from_axis_angle(rot);
    FABMARK_TRY(read_vector(tr, "trajectory/amplitude_mm", s.trajectory.amplitude_mm));
    FABMARK_TRY(tr.number(key("trajectory/period_s"), s.trajectory.period_s));
    FABMARK_TRY(tr.number(key("trajectory/spin_rad_per_s"), s.trajectory.spin_rad_per_s));
    FABMARK_TRY(tr.number(key("trajectory/wobble_rad"), s.trajectory.wobble_rad));
  }
  if (f.has("occluder")) {
    const yaml::Fields oc = f.child("occluder");
    FABMARK_TRY(oc.only_keys(yaml::keys_under(kKeys, "occluder/")));
    Occluder o;
    std::array<double, 3> from{}, to{};
    FABMARK_TRY(oc.vector3(key("occluder/from"), from, yaml::Need::required));
    FABMARK_TRY(oc.vector3(key("occluder/to"), to, yaml::Need::required));
    o.from_left = Eigen::Vector3d(from[0], from[1], from[2]);
    o.to_left = Eigen::Vector3d(to[0], to[1], to[2]);
    FABMARK_TRY(oc.number(key("occluder/radius_mm"), o.radius_mm));
    FABMARK_TRY(read_vector(oc, "occluder/sweep_mm", o.sweep_mm));
    FABMARK_TRY(oc.number(key("occluder/period_s"), o.period_s));
    s.occluder = o;
  }
  return s;
}

std::span<const yaml::Key> scene_file_keys() { return kKeys; }

}  // namespace fabmark::sim
