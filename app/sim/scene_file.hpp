// SPDX-License-Identifier: MIT
// A scene for the virtual rig: which object, its markers, their appearance, and how
// it moves. Read from YAML; the keys are scene_file_keys(), which app/sim/README.md's
// table is generated from (SceneFile.TheReadmeTableIsTheSchemas).
// The cone carries the built-in test layout (default_scene.hpp); other objects have
// no markers until a layout file is given.
#pragma once

#include <optional>
#include <span>
#include <string>

#include "app/geometry/mesh.hpp"
#include "app/markers/layout.hpp"
#include "app/markers/marker_geometry.hpp"
#include "app/rig/virtual_world.hpp"
#include "app/rig/yaml_file.hpp"
#include "app/sim/occluder.hpp"
#include "app/sim/trajectory.hpp"
#include "platform/status.hpp"

namespace fabmark::sim {

struct Scene {
  std::string object = "cone";
  geometry::TriangleMesh mesh;
  markers::MarkerLayout layout;
  markers::Appearance appearance = markers::Appearance::naive;
  Trajectory trajectory;
  std::optional<Occluder> occluder;  // a hand in the way; none by default
};

// The cone with its test layout, base towards the cameras' right and tilted so most
// markers face the IR pair, at the working volume's centre, still.
Result<Scene> default_scene(const rig::VirtualWorld& rig);
// Every key checked against scene_file_keys(): unknown ones are refused with the
// nearest name, numbers outside their ranges with the range.
Result<Scene> read_scene(const std::string& path, const rig::VirtualWorld& rig);
std::span<const yaml::Key> scene_file_keys();
// Loads a named primitive, "bunny" (tests/data/bunny.ply as the paper's
// 127 x 99 x 126 mm object, markers::make_paper_bunny) or a mesh file.
Result<geometry::TriangleMesh> load_object(const std::string& name);

}  // namespace fabmark::sim
