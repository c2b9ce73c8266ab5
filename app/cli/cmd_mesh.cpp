// SPDX-License-Identifier: MIT
// `fabmark mesh info FILE|cone|ball|cylinder|cube` and `fabmark mesh convert IN OUT`.
#include <cstdio>
#include <string>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/geometry/bvh.hpp"
#include "app/geometry/mesh_io.hpp"
#include "app/geometry/primitives.hpp"

namespace fabmark::cli {
namespace {

Result<geometry::TriangleMesh> load(const std::string& what) {
  if (what == "cone") return geometry::make_cone();
  if (what == "ball") return geometry::make_ball();
  if (what == "cylinder") return geometry::make_cylinder();
  if (what == "cube") return geometry::make_cube();
  return geometry::read_mesh(what);
}

int usage() {
  std::fprintf(
      stderr,
      "usage: fabmark mesh info FILE|cone|ball|cylinder|cube\n"
      "       fabmark mesh convert IN OUT   (IN: .ply .obj .stl or a primitive; OUT: .ply .obj .stl, by extension)\n");
  return 2;
}

}  // namespace

int cmd_mesh(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {});
  if (!args) std::fprintf(stderr, "fabmark mesh: %s\n", args.status().c_str());
  if (!args || args->positional().empty()) return usage();
  const auto& pos = args->positional();
  if (pos[0] == "info" && pos.size() == 2) {
    auto mesh = load(pos[1]);
    if (!mesh) {
      std::fprintf(stderr, "fabmark mesh: %s\n", mesh.status().c_str());
      return 1;
    }
    const auto b = mesh->bounds();
    const geometry::Bvh bvh(*mesh);
    std::printf(
        "mesh %s\n  vertices   %zu\n  triangles  %zu\n  box        %.3f x %.3f x %.3f\n  area       %.3f\n"
        "  watertight %s\n  bvh nodes  %zu\n",
        pos[1].c_str(), mesh->vertices.size(), mesh->triangles.size(), b.size().x(), b.size().y(), b.size().z(),
        mesh->surface_area(), mesh->is_watertight() ? "yes" : "no", bvh.node_count());
    return 0;
  }
  if (pos[0] == "convert" && pos.size() == 3) {
    // The output's format and place first: a wrong extension or an unwritable
    // destination is said before the input is read.
    if (Status s = geometry::check_mesh_output(pos[2]); !s) {
      std::fprintf(stderr, "fabmark mesh: %s\n", s.c_str());
      return 2;
    }
    auto mesh = load(pos[1]);
    if (!mesh) {
      std::fprintf(stderr, "fabmark mesh: %s\n", mesh.status().c_str());
      return 1;
    }
    const std::string& out = pos[2];
    const Status s = geometry::write_mesh(out, *mesh);
    if (!s) {
      std::fprintf(stderr, "fabmark mesh: %s\n", s.c_str());
      return 1;
    }
    std::printf("wrote %s (%zu triangles)\n", out.c_str(), mesh->triangles.size());
    return 0;
  }
  return usage();
}

}  // namespace fabmark::cli
