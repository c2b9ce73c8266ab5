// SPDX-License-Identifier: MIT
// The exported 3MF files read back by lib3mf (the 3MF Consortium's own library,
// Debian's lib3mf-dev), not by this project's reader: what a slicer built on it
// would see. Full colour: one closed, consistently oriented mesh whose
// texture2dgroup puts every marker's printed centre within half a texel of the
// layout (the atlas taken from lib3mf's attachment); dual FDM: two closed bodies
// whose default base materials are white and the paper's grey (77, 77, 77) and
// whose volumes add up to the object's.
#include <gtest/gtest.h>

#include <Model/COM/NMR_DLLInterfaces.h>

#include <memory>
#include <string>
#include <vector>

#include "app/fabrication/exporter.hpp"
#include "app/fabrication/inlay_bodies.hpp"
#include "app/geometry/primitives.hpp"
#include "app/image/image_io.hpp"
#include "tests/unit/fabrication/fabrication_fixture.hpp"
#include "tests/unit/fabrication/ink_measure.hpp"

namespace fabmark::fabrication {
namespace {

// lib3mf's reference counting as RAII.
struct Release {
  void operator()(NMR::PLib3MFBase* p) const noexcept { NMR::lib3mf_release(p); }
};
using Handle = std::unique_ptr<NMR::PLib3MFBase, Release>;

struct ReadModel {
  Handle model;
  std::string error;
  unsigned warnings = 0;
};

ReadModel read_3mf(const std::string& path) {
  ReadModel out;
  NMR::PLib3MFModel* model = nullptr;
  if (NMR::lib3mf_createmodel(&model) != LIB3MF_OK) {
    out.error = "lib3mf_createmodel failed";
    return out;
  }
  out.model.reset(model);
  NMR::PLib3MFModelReader* reader = nullptr;
  if (NMR::lib3mf_model_queryreader(model, "3mf", &reader) != LIB3MF_OK) {
    out.error = "no 3mf reader";
    return out;
  }
  const Handle reader_handle(reader);
  if (NMR::lib3mf_reader_readfromfileutf8(reader, path.c_str()) != LIB3MF_OK) {
    DWORD code = 0;
    LPCSTR message = nullptr;
    NMR::lib3mf_getlasterror(reader, &code, &message);
    out.error = "lib3mf could not read " + path + ": " + (message != nullptr ? message : "?");
    return out;
  }
  DWORD warnings = 0;
  NMR::lib3mf_reader_getwarningcount(reader, &warnings);
  out.warnings = warnings;
  return out;
}

struct Body {
  std::string name;
  geometry::TriangleMesh mesh;  // with corner_uvs when the object is textured
  bool manifold = false;
  NMR::eModelPropertyType property = NMR::MODELPROPERTYTYPE_NONE;
  DWORD material_group = 0, material_index = 0;  // the default property, base materials
  DWORD texture_id = 0;
};

std::vector<Body> bodies(NMR::PLib3MFModel* model) {
  std::vector<Body> out;
  NMR::PLib3MFModelResourceIterator* it = nullptr;
  if (NMR::lib3mf_model_getmeshobjects(model, &it) != LIB3MF_OK) return out;
  const Handle iterator(it);
  BOOL more = false;
  while (NMR::lib3mf_resourceiterator_movenext(it, &more) == LIB3MF_OK && more) {
    NMR::PLib3MFModelResource* r = nullptr;
    if (NMR::lib3mf_resourceiterator_getcurrent(it, &r) != LIB3MF_OK) break;
    const Handle resource(r);
    Body b;
    char name[256] = {};
    ULONG needed = 0;
    NMR::lib3mf_object_getnameutf8(r, name, sizeof name, &needed);
    b.name = name;
    DWORD nv = 0, nt = 0;
    NMR::lib3mf_meshobject_getvertexcount(r, &nv);
    NMR::lib3mf_meshobject_gettrianglecount(r, &nt);
    std::vector<NMR::MODELMESHVERTEX> v(nv);
    std::vector<NMR::MODELMESHTRIANGLE> t(nt);
    NMR::lib3mf_meshobject_getvertices(r, v.data(), nv, nullptr);
    NMR::lib3mf_meshobject_gettriangleindices(r, t.data(), nt, nullptr);
    for (const auto& p : v) b.mesh.vertices.emplace_back(p.m_fPosition[0], p.m_fPosition[1], p.m_fPosition[2]);
    for (const auto& tri : t) b.mesh.triangles.push_back({tri.m_nIndices[0], tri.m_nIndices[1], tri.m_nIndices[2]});
    BOOL manifold = false;
    NMR::lib3mf_meshobject_ismanifoldandoriented(r, &manifold);
    b.manifold = manifold != 0;
    NMR::PLib3MFPropertyHandler* ph = nullptr;
    if (NMR::lib3mf_meshobject_createpropertyhandler(r, &ph) == LIB3MF_OK) {
      const Handle handler(ph);
      if (nt > 0) NMR::lib3mf_propertyhandler_getpropertytype(ph, 0, &b.property);
      if (b.property == NMR::MODELPROPERTYTYPE_TEXCOORD2D) {
        std::vector<NMR::MODELMESHTEXTURE2D> uv(nt);
        NMR::lib3mf_propertyhandler_gettexturearray(ph, uv.data());
        b.texture_id = nt > 0 ? uv[0].m_nTextureID : 0;
        for (const auto& c : uv)
          b.mesh.corner_uvs.push_back({Eigen::Vector2f(c.m_fU[0], c.m_fV[0]), Eigen::Vector2f(c.m_fU[1], c.m_fV[1]),
                                       Eigen::Vector2f(c.m_fU[2], c.m_fV[2])});
      }
      if (b.property == NMR::MODELPROPERTYTYPE_BASEMATERIALS)
        NMR::lib3mf_propertyhandler_getbasematerial(ph, 0, &b.material_group, &b.material_index);
    }
    out.push_back(std::move(b));
  }
  return out;
}

TEST(Lib3mfReadback, FullColourTextureGroupPutsEveryMarkerCentreWithinHalfATexel) {
  const testing::ScratchDir scratch("fabmark_lib3mf_fc_");
  const ExportRequest rq = testing::cone_request(scratch.dir());
  auto r = export_print(rq);
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  const ReadModel read = read_3mf(scratch.path("cone_textured.3mf"));
  ASSERT_TRUE(read.error.empty()) << read.error;
  EXPECT_EQ(read.warnings, 0u);
  auto* model = static_cast<NMR::PLib3MFModel*>(read.model.get());
  const std::vector<Body> objects = bodies(model);
  ASSERT_EQ(objects.size(), 1u);
  const Body& b = objects[0];
  EXPECT_TRUE(b.manifold);
  EXPECT_TRUE(b.mesh.is_watertight());
  ASSERT_EQ(b.property, NMR::MODELPROPERTYTYPE_TEXCOORD2D);
  ASSERT_EQ(b.mesh.corner_uvs.size(), b.mesh.triangles.size());
  // The texture lib3mf resolves the group to, and its bytes as lib3mf reads them.
  NMR::PLib3MFModelTexture2D* texture = nullptr;
  ASSERT_EQ(NMR::lib3mf_model_gettexture2dbyid(model, b.texture_id, &texture), LIB3MF_OK);
  const Handle texture_handle(texture);
  NMR::eModelTexture2DType type = NMR::MODELTEXTURETYPE_UNKNOWN;
  NMR::lib3mf_texture2d_getcontenttype(texture, &type);
  EXPECT_EQ(type, NMR::MODELTEXTURETYPE_PNG);
  NMR::PLib3MFModelAttachment* attachment = nullptr;
  ASSERT_EQ(NMR::lib3mf_texture2d_getattachment(texture, &attachment), LIB3MF_OK);
  const Handle attachment_handle(attachment);
  ULONG64 size = 0;
  NMR::lib3mf_attachment_getstreamsize(attachment, &size);
  ASSERT_GT(size, 0u);
  std::string png(size, '\0');
  ASSERT_EQ(NMR::lib3mf_attachment_writetobuffer(attachment, reinterpret_cast<BYTE*>(png.data()), size), LIB3MF_OK);
  auto atlas = image::decode_image(png, "atlas.png");
  ASSERT_TRUE(atlas.is_ok()) << atlas.status().c_str();
  const ExportOptions o;
  const auto ink = testing::atlas_ink(b.mesh, *atlas, rq.layout, o);
  for (std::size_t m = 0; m < rq.layout.markers.size(); ++m) {
    // As for the project's own reader (dual_fdm_test): half a 600 dpi texel, 0.021 mm.
    EXPECT_LT(ink.in_plane_error(rq.layout.markers[m], m), 0.5 * o.texel_mm()) << "marker " << m;
  }
  EXPECT_LT(ink.stray, 1.0 / 178);
}

TEST(Lib3mfReadback, DualFdmHasTwoClosedBodiesOfWhiteAndTheMarkerGrey) {
  const testing::ScratchDir scratch("fabmark_lib3mf_fdm_");
  ExportRequest rq = testing::cone_request(scratch.dir());
  rq.options.printer = Printer::dual_fdm;
  rq.options.appearance = markers::Appearance::covering;
  auto r = export_print(rq);
  ASSERT_TRUE(r.is_ok()) << r.status().c_str();
  const ReadModel read = read_3mf(scratch.path("cone_dual.3mf"));
  ASSERT_TRUE(read.error.empty()) << read.error;
  EXPECT_EQ(read.warnings, 0u);
  auto* model = static_cast<NMR::PLib3MFModel*>(read.model.get());
  const std::vector<Body> objects = bodies(model);
  ASSERT_EQ(objects.size(), 2u);
  double volume = 0;
  for (std::size_t k = 0; k < 2; ++k) {
    const Body& b = objects[k];
    EXPECT_TRUE(b.manifold) << b.name;
    EXPECT_TRUE(b.mesh.is_watertight()) << b.name;
    ASSERT_EQ(b.property, NMR::MODELPROPERTYTYPE_BASEMATERIALS) << b.name;
    EXPECT_EQ(b.material_index, k) << b.name;
    NMR::PLib3MFModelBaseMaterial* materials = nullptr;
    ASSERT_EQ(NMR::lib3mf_model_getbasematerialbyid(model, b.material_group, &materials), LIB3MF_OK);
    const Handle materials_handle(materials);
    BYTE red = 0, green = 0, blue = 0, alpha = 0;
    ASSERT_EQ(NMR::lib3mf_basematerial_getdisplaycolor(materials, b.material_index, &red, &green, &blue, &alpha),
              LIB3MF_OK);
    const ExportOptions o;
    const auto& rgb = k == 0 ? o.background_rgb : o.marker_rgb;  // white body, grey inlays
    EXPECT_EQ(red, rgb[0]) << b.name;
    EXPECT_EQ(green, rgb[1]) << b.name;
    EXPECT_EQ(blue, rgb[2]) << b.name;
    volume += enclosed_volume(b.mesh);
  }
  // The bodies fill the object (the STL pair's bound: float coordinates of a 100 mm
  // object leave a relative error near 1e-6 on the volume).
  const double original = enclosed_volume(geometry::make_cone());
  EXPECT_NEAR(volume, original, 1e-5 * original);
}

}  // namespace
}  // namespace fabmark::fabrication
