// SPDX-License-Identifier: MIT
#include "app/fabrication/textured_obj.hpp"

#include <cstdio>
#include <unordered_map>
#include <vector>

namespace fabmark::fabrication {

std::string encode_textured_obj(const TexturedMesh& textured, const std::string& mtl_name) {
  const auto& mesh = textured.mesh;
  std::string out = "# written by fabmark export: marker atlas baked at the print resolution\n";
  out += "mtllib " + mtl_name + "\n";
  char buf[160];
  for (const auto& v : mesh.vertices) {
    std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
    out += buf;
  }
  // A vertex has one texture coordinate per chart it belongs to.
  std::unordered_map<std::uint64_t, std::uint32_t> corner_index;
  std::vector<std::array<std::uint32_t, 3>> face_uv(mesh.triangles.size());
  std::uint32_t next = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t key = (static_cast<std::uint64_t>(mesh.triangles[t][k]) << 20) |
                                static_cast<std::uint64_t>(textured.triangle_chart[t]);
      const auto [it, fresh] = corner_index.emplace(key, next);
      if (fresh) {
        const Eigen::Vector2f& uv = mesh.corner_uvs[t][k];
        std::snprintf(buf, sizeof buf, "vt %.9g %.9g\n", uv.x(), uv.y());
        out += buf;
        ++next;
      }
      face_uv[t][k] = it->second;
    }
  }
  out += "usemtl print\n";
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& f = mesh.triangles[t];
    std::snprintf(buf, sizeof buf, "f %u/%u %u/%u %u/%u\n", f[0] + 1, face_uv[t][0] + 1, f[1] + 1, face_uv[t][1] + 1,
                  f[2] + 1, face_uv[t][2] + 1);
    out += buf;
  }
  return out;
}

std::string encode_mtl(const std::string& png_name) {
  // Kd 1 so the map is the colour; no specular: the print is matte (Lambertian,
  // paper section 3.4).
  return "# written by fabmark export\nnewmtl print\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd " + png_name + "\n";
}

}  // namespace fabmark::fabrication
