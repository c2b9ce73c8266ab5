// SPDX-License-Identifier: MIT
#include "app/fabrication/textured_obj.hpp"

#include <cstdio>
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
  const TextureCorners corners = texture_corners(textured);
  for (const Eigen::Vector2f& uv : corners.uvs) {
    std::snprintf(buf, sizeof buf, "vt %.9g %.9g\n", uv.x(), uv.y());
    out += buf;
  }
  // One normal per vertex (the smooth shading viewers show), indexed as the vertex is.
  const bool normals = mesh.normals.size() == mesh.vertices.size();
  if (normals) {
    for (const auto& n : mesh.normals) {
      std::snprintf(buf, sizeof buf, "vn %.6g %.6g %.6g\n", n.x(), n.y(), n.z());
      out += buf;
    }
  }
  const auto& face_uv = corners.face_uv;
  out += "usemtl print\n";
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& f = mesh.triangles[t];
    if (normals)
      std::snprintf(buf, sizeof buf, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", f[0] + 1, face_uv[t][0] + 1, f[0] + 1, f[1] + 1,
                    face_uv[t][1] + 1, f[1] + 1, f[2] + 1, face_uv[t][2] + 1, f[2] + 1);
    else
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
