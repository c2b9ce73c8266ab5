// SPDX-License-Identifier: MIT
#include "app/fabrication/exporter.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <vector>

#include "app/fabrication/inlay_bodies.hpp"
#include "app/fabrication/layout_check.hpp"
#include "app/fabrication/marker_paint.hpp"
#include "app/fabrication/refine.hpp"
#include "app/fabrication/texture_atlas.hpp"
#include "app/fabrication/textured_obj.hpp"
#include "app/fabrication/threemf.hpp"
#include "app/geometry/mesh_io.hpp"
#include "app/image/image_io.hpp"
#include "app/markers/marker_geometry.hpp"
#include "app/markers/printed_marker.hpp"
#include "platform/atomic_file.hpp"

namespace fabmark::fabrication {
namespace {

std::string stem_of(const std::string& object) {
  const std::string stem = std::filesystem::path(object).stem().string();
  return stem.empty() ? "object" : stem;
}

std::vector<RefineRegion> regions(const MarkerPaint& paint, auto max_edge_of) {
  std::vector<RefineRegion> out;
  const auto& markers = paint.layout().markers;
  for (std::size_t m = 0; m < markers.size(); ++m) {
    RefineRegion r;
    r.centre = markers[m].centre.cast<float>();
    // Everything the marker paints (its reach), and one edge more so a triangle
    // that enters the reach is refined through.
    r.max_edge_mm = static_cast<float>(max_edge_of(markers[m]));
    r.radius_mm = static_cast<float>(paint.reach_mm(m)) + r.max_edge_mm;
    out.push_back(r);
  }
  return out;
}

Status write_text(const std::string& dir, const std::string& name, const std::string& text) {
  return write_file_atomic((std::filesystem::path(dir) / name).string(), text);
}

Status export_fullcolour(const ExportRequest& rq, const MarkerPaint& paint, PrintReport& report,
                         const std::function<void(const std::string&)>& say, cv::Mat& atlas_bgr,
                         std::vector<Chart>& charts) {
  const auto& o = rq.options;
  const std::string stem = stem_of(rq.object);
  const auto dir = std::filesystem::path(rq.out_dir);

  say("refining the mesh under the markers for the atlas charts");
  const auto chart_mesh = refine_near(
      rq.mesh, regions(paint, [](const markers::MarkerPlacement& m) { return kChartEdgeFraction * m.size; }));
  say("baking the atlas at " + std::to_string(static_cast<int>(o.dpi)) + " dpi");
  auto textured = bake_atlas(chart_mesh, paint, o);
  if (!textured) return textured.status();
  atlas_bgr = atlas_colours(textured->darkness, o);
  charts = textured->charts;
  report.atlas_size = atlas_bgr.size();
  report.textured_triangles = textured->mesh.triangles.size();
  const std::string png = stem + "_atlas.png", mtl = stem + "_textured.mtl", obj = stem + "_textured.obj";
  auto png_bytes = image::encode_image(atlas_bgr, "png");
  if (!png_bytes) return png_bytes.status();
  FABMARK_TRY(write_file_atomic((dir / png).string(), *png_bytes));
  FABMARK_TRY(write_text(rq.out_dir, mtl, encode_mtl(png)));
  FABMARK_TRY(write_text(rq.out_dir, obj, encode_textured_obj(*textured, mtl)));
  report.files.push_back({obj, "textured mesh (OBJ), texture coordinates into the atlas"});
  report.files.push_back({mtl, "its material: map_Kd = the atlas"});
  report.files.push_back({png, "the atlas, charts baked at the print resolution"});
  auto package = encode_3mf_textured(*textured, *png_bytes, stem);
  if (!package) return package.status();
  const std::string threemf = stem + "_textured.3mf";
  FABMARK_TRY(write_file_atomic((dir / threemf).string(), *package));
  report.files.push_back({threemf, "3MF, the atlas as a texture2dgroup (Materials Extension)"});

  say("refining the mesh under the markers for vertex colours");
  const auto colour_edge = [](const markers::MarkerPlacement& m) {
    return kColourEdgeOfFeature * (markers::kRingInner - markers::kCheckerRadius) * m.size;
  };
  auto coloured = refine_near(rq.mesh, regions(paint, colour_edge));
  coloured.colours.resize(coloured.vertices.size());
  for (std::size_t v = 0; v < coloured.vertices.size(); ++v)
    coloured.colours[v] =
        mix_colour(o.background_rgb, o.marker_rgb, paint.darkness_at(coloured.vertices[v], coloured.normals[v]));
  report.coloured_vertices = coloured.vertices.size();
  report.coloured_triangles = coloured.triangles.size();
  double edge = 0;
  for (const auto& m : rq.layout.markers) edge = std::max(edge, colour_edge(m));
  report.coloured_max_edge_mm = edge;
  const std::string ply = stem + "_vertex_colour.ply";
  FABMARK_TRY(geometry::write_ply((dir / ply).string(), coloured));
  report.files.push_back({ply, "per-vertex colour (PLY, binary), refined under the markers"});
  return Status::ok();
}

Status export_dual_fdm(const ExportRequest& rq, PrintReport& report,
                       const std::function<void(const std::string&)>& say) {
  const auto& o = rq.options;
  const std::string stem = stem_of(rq.object);
  const auto dir = std::filesystem::path(rq.out_dir);
  say("sinking the inlays under the cover");
  auto bodies = make_inlay_bodies(rq.mesh, rq.layout, o, rq.layout_name);
  if (!bodies) return bodies.status();
  report.original_volume_mm3 = bodies->original_volume_mm3;
  report.white_volume_mm3 = bodies->white_volume_mm3;
  report.inlay_volume_mm3 = bodies->inlay_volume_mm3;
  report.white_triangles = bodies->white.triangles.size();
  report.inlay_triangles = bodies->inlays.triangles.size();
  const std::string white = stem + "_white.stl", inlays = stem + "_inlays.stl", threemf = stem + "_dual.3mf";
  FABMARK_TRY(geometry::write_stl((dir / white).string(), bodies->white));
  FABMARK_TRY(geometry::write_stl((dir / inlays).string(), bodies->inlays));
  const ThreeMfBody parts[] = {{"white", &bodies->white, o.background_rgb}, {"inlays", &bodies->inlays, o.marker_rgb}};
  auto package = encode_3mf_bodies(parts);
  if (!package) return package.status();
  FABMARK_TRY(write_file_atomic((dir / threemf).string(), *package));
  report.files.push_back({white, "white body (binary STL): the object with a cavity per inlay"});
  report.files.push_back({inlays, "grey inlays (binary STL), under the cover"});
  report.files.push_back({threemf, "3MF: both bodies, two base materials"});
  return Status::ok();
}

// The picture of a dual-FDM print shows what the inlays cover: the sharp marker.
void bake_picture_atlas(const ExportRequest& rq, cv::Mat& atlas_bgr, std::vector<Chart>& charts) {
  ExportOptions o = rq.options;
  o.dpi = 150;
  const MarkerPaint sharp(rq.layout, markers::printed_marker(markers::Appearance::naive));
  const auto chart_mesh = refine_near(
      rq.mesh, regions(sharp, [](const markers::MarkerPlacement& m) { return kChartEdgeFraction * m.size; }));
  auto textured = bake_atlas(chart_mesh, sharp, o);
  if (!textured) return;  // the picture is a courtesy; the bodies are the output
  atlas_bgr = atlas_colours(textured->darkness, o);
  charts = textured->charts;
}

}  // namespace

Result<PrintReport> export_print(const ExportRequest& rq, const std::function<void(const std::string&)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  const auto& o = rq.options;
  if (o.printer == Printer::fullcolour && o.appearance == markers::Appearance::covering) {
    return Status::error(ErrorCode::invalid_argument,
                         "--appearance covering needs --printer dual-fdm: the cover is a layer of the white material "
                         "(paper section 3.2.1)");
  }
  if (o.printer == Printer::dual_fdm && o.appearance != markers::Appearance::covering) {
    return Status::error(ErrorCode::invalid_argument,
                         "--printer dual-fdm prints --appearance covering only: two filaments have no gradations for "
                         "smoothing, and an uncovered inlay is the naive marker a full-colour printer makes");
  }
  if (const Status s = rq.mesh.validate(); !s) return Status(s).prefix("%s: ", rq.object.c_str());
  auto check = check_layout(rq.mesh, rq.layout, o, rq.layout_name);
  if (!check) return check.status();
  std::error_code ec;
  std::filesystem::create_directories(rq.out_dir, ec);
  if (ec) {
    return Status::error(ErrorCode::io_error, "%s: cannot create the output folder: %s", rq.out_dir.c_str(),
                         ec.message().c_str());
  }

  PrintReport report;
  report.object = rq.object;
  report.layout_name = rq.layout_name;
  report.options = o;
  report.check = std::move(*check);
  report.smoothing = rq.smoothing;
  std::vector<markers::PrintedMarker> printed;
  for (const auto& m : rq.layout.markers) {
    double sigma = o.smoothing_sigma_s;
    for (const auto& d : rq.smoothing)
      if (d.detectable && std::abs(d.size_mm - m.size) < 1e-6) sigma = d.sigma_s;
    printed.push_back(markers::printed_marker(o.appearance, sigma));
  }
  const MarkerPaint paint(rq.layout, printed);
  cv::Mat atlas_bgr;
  std::vector<Chart> charts;
  if (o.printer == Printer::fullcolour) {
    FABMARK_TRY(export_fullcolour(rq, paint, report, say, atlas_bgr, charts));
  } else {
    FABMARK_TRY(export_dual_fdm(rq, report, say));
    bake_picture_atlas(rq, atlas_bgr, charts);
  }

  report.files.push_back({"print_report.txt", "this report"});
  report.files.push_back({"print_report.json", "this report for programs"});
  report.files.push_back({"print_report.png", "every marker's chart, warnings framed in red"});
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  FABMARK_TRY(write_text(rq.out_dir, "print_report.txt", report_text(report)));
  FABMARK_TRY(write_text(rq.out_dir, "print_report.json", report_json(report)));
  if (!atlas_bgr.empty()) {
    FABMARK_TRY(image::write_image((std::filesystem::path(rq.out_dir) / "print_report.png").string(),
                                   report_picture(report, atlas_bgr, charts)));
  }
  return report;
}

}  // namespace fabmark::fabrication
