// SPDX-License-Identifier: MIT
#include "app/fabrication/threemf.hpp"

#include <cstdio>
#include <vector>

#include "app/fabrication/zip_writer.hpp"

namespace fabmark::fabrication {
namespace {

constexpr const char* kCoreNs = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02";
constexpr const char* kMaterialNs = "http://schemas.microsoft.com/3dmanufacturing/material/2015/02";
constexpr const char* kModelPart = "3D/3dmodel.model";
constexpr const char* kAtlasPart = "3D/Textures/atlas.png";

std::string content_types(bool with_png) {
  std::string s =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\n"
      " <Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>\n"
      " <Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>\n";
  if (with_png) {
    s += " <Default Extension=\"png\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodeltexture\"/>\n";
  }
  return s + "</Types>\n";
}

std::string root_relationships() {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n"
         " <Relationship Target=\"/3D/3dmodel.model\" Id=\"rel0\" "
         "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/>\n"
         "</Relationships>\n";
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

void append_vertices(std::string& s, const geometry::TriangleMesh& mesh) {
  char buf[128];
  s += "   <vertices>\n";
  for (const auto& v : mesh.vertices) {
    std::snprintf(buf, sizeof buf, "    <vertex x=\"%.9g\" y=\"%.9g\" z=\"%.9g\"/>\n", v.x(), v.y(), v.z());
    s += buf;
  }
  s += "   </vertices>\n";
}

std::string hex_colour(const Rgb& c) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02X%02X%02X", c[0], c[1], c[2]);
  return buf;
}

}  // namespace

Result<std::string> encode_3mf_bodies(std::span<const ThreeMfBody> bodies) {
  if (bodies.empty()) return Status::error(ErrorCode::invalid_argument, "3MF: expected at least one body");
  std::string model =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" xmlns=\"";
  model += kCoreNs;
  model += "\">\n <metadata name=\"Application\">fabmark export</metadata>\n <resources>\n  <basematerials id=\"1\">\n";
  for (const auto& b : bodies)
    model += "   <base name=\"" + xml_escape(b.name) + "\" displaycolor=\"" + hex_colour(b.colour) + "\"/>\n";
  model += "  </basematerials>\n";
  char buf[160];
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const auto& mesh = *bodies[i].mesh;
    if (Status s = mesh.validate(); !s) return s.prefix("3MF body '%s': ", bodies[i].name.c_str());
    std::snprintf(buf, sizeof buf,
                  "  <object id=\"%zu\" type=\"model\" name=\"%s\" pid=\"1\" pindex=\"%zu\">\n  <mesh>\n", i + 2,
                  xml_escape(bodies[i].name).c_str(), i);
    model += buf;
    append_vertices(model, mesh);
    model += "   <triangles>\n";
    for (const auto& t : mesh.triangles) {
      std::snprintf(buf, sizeof buf, "    <triangle v1=\"%u\" v2=\"%u\" v3=\"%u\"/>\n", t[0], t[1], t[2]);
      model += buf;
    }
    model += "   </triangles>\n  </mesh>\n  </object>\n";
  }
  model += " </resources>\n <build>\n";
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    std::snprintf(buf, sizeof buf, "  <item objectid=\"%zu\"/>\n", i + 2);
    model += buf;
  }
  model += " </build>\n</model>\n";
  ZipWriter zip;
  FABMARK_TRY(zip.add("[Content_Types].xml", content_types(false)));
  FABMARK_TRY(zip.add("_rels/.rels", root_relationships()));
  FABMARK_TRY(zip.add(kModelPart, model));
  return zip.finish();
}

Result<std::string> encode_3mf_textured(const TexturedMesh& textured, const std::string& atlas_png,
                                        const std::string& name) {
  const auto& mesh = textured.mesh;
  if (Status s = mesh.validate(); !s) return s.prefix("3MF '%s': ", name.c_str());
  if (mesh.corner_uvs.size() != mesh.triangles.size()) {
    return Status::error(ErrorCode::invalid_argument, "3MF '%s': the mesh has no texture coordinates", name.c_str());
  }
  // texture2d id 1, texture2dgroup id 2, object id 3. The Materials Extension
  // puts (0, 0) at the texture's lower left, as OBJ does.
  std::string model =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" xmlns=\"";
  model += kCoreNs;
  model += "\" xmlns:m=\"";
  model += kMaterialNs;
  model += "\" requiredextensions=\"m\">\n <metadata name=\"Application\">fabmark export</metadata>\n <resources>\n";
  model += "  <m:texture2d id=\"1\" path=\"/";
  model += kAtlasPart;
  model += "\" contenttype=\"image/png\" tilestyleu=\"clamp\" tilestylev=\"clamp\" filter=\"auto\"/>\n";
  model += "  <m:texture2dgroup id=\"2\" texid=\"1\">\n";
  char buf[160];
  const TextureCorners corners = texture_corners(textured);
  for (const Eigen::Vector2f& uv : corners.uvs) {
    std::snprintf(buf, sizeof buf, "   <m:tex2coord u=\"%.9g\" v=\"%.9g\"/>\n", uv.x(), uv.y());
    model += buf;
  }
  const auto& face_uv = corners.face_uv;
  model += "  </m:texture2dgroup>\n";
  model += "  <object id=\"3\" type=\"model\" name=\"" + xml_escape(name) + "\" pid=\"2\" pindex=\"0\">\n  <mesh>\n";
  append_vertices(model, mesh);
  model += "   <triangles>\n";
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& f = mesh.triangles[t];
    std::snprintf(buf, sizeof buf,
                  "    <triangle v1=\"%u\" v2=\"%u\" v3=\"%u\" pid=\"2\" p1=\"%u\" p2=\"%u\" p3=\"%u\"/>\n", f[0], f[1],
                  f[2], face_uv[t][0], face_uv[t][1], face_uv[t][2]);
    model += buf;
  }
  model +=
      "   </triangles>\n  </mesh>\n  </object>\n </resources>\n <build>\n  <item objectid=\"3\"/>\n </build>\n"
      "</model>\n";
  const std::string model_rels =
      std::string(
          "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
          "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n"
          " <Relationship Target=\"/") +
      kAtlasPart +
      "\" Id=\"rel1\" Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dtexture\"/>\n"
      "</Relationships>\n";
  ZipWriter zip;
  FABMARK_TRY(zip.add("[Content_Types].xml", content_types(true)));
  FABMARK_TRY(zip.add("_rels/.rels", root_relationships()));
  FABMARK_TRY(zip.add(kModelPart, model));
  FABMARK_TRY(zip.add("3D/_rels/3dmodel.model.rels", model_rels));
  FABMARK_TRY(zip.add(kAtlasPart, atlas_png));
  return zip.finish();
}

}  // namespace fabmark::fabrication
