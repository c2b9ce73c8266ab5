// SPDX-License-Identifier: MIT
#include "app/fabrication/print_report.hpp"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace fabmark::fabrication {
namespace {

std::string format(const char* f, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += format("\\u%04x", c);
    } else {
      out += c;
    }
  }
  return out + "\"";
}

bool marker_warned(const PrintReport& r, std::size_t m) {
  return std::any_of(r.check.warnings.begin(), r.check.warnings.end(),
                     [m](const Warning& w) { return w.marker == static_cast<int>(m); });
}

void size_range(const PrintReport& r, double& lo, double& hi) {
  lo = 1e30;
  hi = 0;
  for (const auto& m : r.check.markers) {
    lo = std::min(lo, m.size_mm);
    hi = std::max(hi, m.size_mm);
  }
}

}  // namespace

std::string report_text(const PrintReport& r) {
  const auto& o = r.options;
  double lo = 0, hi = 0;
  size_range(r, lo, hi);
  std::string s = format("fabmark export: %s with %s, appearance %s, printer %s\n", r.object.c_str(),
                         r.layout_name.c_str(), markers::to_string(o.appearance), to_string(o.printer));
  s += format("markers: %zu, sizes %.1f to %.1f mm, smallest feature %.3f mm (printer dot %.3f mm)\n",
              r.check.markers.size(), lo, hi, r.check.smallest_feature_mm, o.resolution_mm());
  if (o.printer == Printer::fullcolour) {
    s += format("colours: marker RGB (%d, %d, %d) on (%d, %d, %d), %s", o.marker_rgb[0], o.marker_rgb[1],
                o.marker_rgb[2], o.background_rgb[0], o.background_rgb[1], o.background_rgb[2],
                o.appearance != markers::Appearance::smoothing ? "sharp edges\n"
                : r.smoothing.empty() ? format("Gaussian blur sigma %.3f s\n", r.options.smoothing_sigma_s).c_str()
                                      : "Gaussian blur designed per marker size (below)\n");
    s += format("atlas: %d x %d texels at %.0f dpi (%.4f mm a texel), gutter %d texels; textured mesh %zu triangles\n",
                r.atlas_size.width, r.atlas_size.height, o.dpi, o.texel_mm(), o.gutter_texels, r.textured_triangles);
    s += format("vertex colours: %zu vertices, %zu triangles, edges up to %.3f mm under the markers\n",
                r.coloured_vertices, r.coloured_triangles, r.coloured_max_edge_mm);
  } else {
    s += format(
        "bodies: inlays %.1f mm^3 (%zu triangles), white %.1f mm^3 (%zu triangles), original %.1f mm^3; "
        "cover %.2f mm, inlay depth %.2f mm\n",
        r.inlay_volume_mm3, r.inlay_triangles, r.white_volume_mm3, r.white_triangles, r.original_volume_mm3, o.cover_mm,
        o.inlay_depth_mm);
  }
  for (const auto& d : r.smoothing) {
    s += format("smoothing for %.1f mm markers: sigma %.3f s (%.3f mm), the largest the detector still finds%s:",
                d.size_mm, d.sigma_s, d.sigma_s * d.size_mm, d.detectable ? "" : " (NOT EVEN SHARP)");
    for (const auto& t : d.trials) s += format(" %.2f:%d/%d,%.2fpx", t.sigma_s, t.found, t.views, t.max_error_px);
    s += "\n";
  }
  s += "  #   size mm  feature mm  off surface mm  normal deg  plane dev mm  normal spread deg\n";
  for (std::size_t m = 0; m < r.check.markers.size(); ++m) {
    const auto& c = r.check.markers[m];
    s += format("%3zu  %8.2f  %10.3f  %14.4f  %10.1f  %12.3f  %17.1f%s\n", m, c.size_mm, c.smallest_feature_mm,
                c.surface_distance_mm, c.normal_angle_deg, c.plane_deviation_mm, c.normal_spread_deg,
                marker_warned(r, m) ? "  (!)" : "");
  }
  s += format("warnings: %zu\n", r.check.warnings.size());
  for (const auto& w : r.check.warnings) s += "  " + w.text + "\n";
  s += "files:\n";
  for (const auto& f : r.files) s += format("  %-28s %s\n", f.name.c_str(), f.what.c_str());
  s += format("took %.1f s\n", r.seconds);
  return s;
}

std::string report_json(const PrintReport& r) {
  const auto& o = r.options;
  double lo = 0, hi = 0;
  size_range(r, lo, hi);
  std::string s = "{\n";
  s += format("  \"object\": %s,\n  \"layout\": %s,\n", json_string(r.object).c_str(),
              json_string(r.layout_name).c_str());
  s += format("  \"appearance\": \"%s\",\n  \"printer\": \"%s\",\n", markers::to_string(o.appearance),
              to_string(o.printer));
  s += format("  \"marker_count\": %zu,\n  \"size_min_mm\": %.4f,\n  \"size_max_mm\": %.4f,\n", r.check.markers.size(),
              lo, hi);
  s += format("  \"smallest_feature_mm\": %.4f,\n  \"printer_resolution_mm\": %.4f,\n", r.check.smallest_feature_mm,
              o.resolution_mm());
  s += format("  \"marker_rgb\": [%d, %d, %d],\n  \"background_rgb\": [%d, %d, %d],\n", o.marker_rgb[0],
              o.marker_rgb[1], o.marker_rgb[2], o.background_rgb[0], o.background_rgb[1], o.background_rgb[2]);
  if (o.printer == Printer::fullcolour) {
    s += format("  \"dpi\": %.1f,\n  \"texel_mm\": %.5f,\n  \"atlas\": [%d, %d],\n  \"gutter_texels\": %d,\n", o.dpi,
                o.texel_mm(), r.atlas_size.width, r.atlas_size.height, o.gutter_texels);
    s += format("  \"smoothing_sigma_s\": %.4f,\n",
                o.appearance != markers::Appearance::smoothing || !r.smoothing.empty() ? 0.0 : o.smoothing_sigma_s);
    s += format("  \"textured_triangles\": %zu,\n  \"coloured_vertices\": %zu,\n  \"coloured_triangles\": %zu,\n",
                r.textured_triangles, r.coloured_vertices, r.coloured_triangles);
    s += format("  \"coloured_max_edge_mm\": %.4f,\n", r.coloured_max_edge_mm);
  } else {
    s += format("  \"cover_mm\": %.3f,\n  \"inlay_depth_mm\": %.3f,\n", o.cover_mm, o.inlay_depth_mm);
    s += format("  \"original_volume_mm3\": %.3f,\n  \"white_volume_mm3\": %.3f,\n  \"inlay_volume_mm3\": %.3f,\n",
                r.original_volume_mm3, r.white_volume_mm3, r.inlay_volume_mm3);
  }
  s += "  \"smoothing_designs\": [";
  for (std::size_t i = 0; i < r.smoothing.size(); ++i) {
    const auto& d = r.smoothing[i];
    s += format("%s{\"size_mm\": %.4f, \"sigma_s\": %.4f, \"detectable\": %s, \"trials\": [", i ? ", " : "", d.size_mm,
                d.sigma_s, d.detectable ? "true" : "false");
    for (std::size_t k = 0; k < d.trials.size(); ++k) {
      const auto& t = d.trials[k];
      s += format("%s{\"sigma_s\": %.4f, \"found\": %d, \"views\": %d, \"max_error_px\": %.4f}", k ? ", " : "",
                  t.sigma_s, t.found, t.views, t.max_error_px);
    }
    s += "]}";
  }
  s += "],\n";
  s += "  \"markers\": [\n";
  for (std::size_t m = 0; m < r.check.markers.size(); ++m) {
    const auto& c = r.check.markers[m];
    s += format(
        "    {\"index\": %zu, \"size_mm\": %.4f, \"smallest_feature_mm\": %.4f, \"surface_distance_mm\": %.5f, "
        "\"normal_angle_deg\": %.2f, \"plane_deviation_mm\": %.4f, \"normal_spread_deg\": %.2f}%s\n",
        m, c.size_mm, c.smallest_feature_mm, c.surface_distance_mm, c.normal_angle_deg, c.plane_deviation_mm,
        c.normal_spread_deg, m + 1 < r.check.markers.size() ? "," : "");
  }
  s += "  ],\n  \"warnings\": [\n";
  for (std::size_t i = 0; i < r.check.warnings.size(); ++i) {
    const auto& w = r.check.warnings[i];
    s += format("    {\"marker\": %d, \"text\": %s}%s\n", w.marker, json_string(w.text).c_str(),
                i + 1 < r.check.warnings.size() ? "," : "");
  }
  s += "  ],\n  \"files\": [";
  for (std::size_t i = 0; i < r.files.size(); ++i) s += (i ? ", " : "") + json_string(r.files[i].name);
  s += format("],\n  \"seconds\": %.3f\n}\n", r.seconds);
  return s;
}

cv::Mat report_picture(const PrintReport& r, const cv::Mat& atlas_bgr, const std::vector<Chart>& charts) {
  constexpr int kTile = 200, kLabel = 22, kColumns = 6;
  std::vector<const Chart*> marker_charts;
  for (const auto& c : charts)
    if (c.marker >= 0) marker_charts.push_back(&c);
  const int n = static_cast<int>(marker_charts.size());
  const int cols = std::max(1, std::min(kColumns, n));
  const int rows = std::max(1, (n + cols - 1) / cols);
  cv::Mat out(rows * (kTile + kLabel) + 30, cols * kTile, CV_8UC3, cv::Scalar(235, 235, 235));
  const std::string title = r.object + "  " + markers::to_string(r.options.appearance) + " / " +
                            to_string(r.options.printer) + "  " + std::to_string(n) + " markers, " +
                            std::to_string(r.check.warnings.size()) + " warnings";
  cv::putText(out, title, {6, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (int i = 0; i < n; ++i) {
    const Chart& c = *marker_charts[static_cast<std::size_t>(i)];
    const int x0 = (i % cols) * kTile, y0 = 30 + (i / cols) * (kTile + kLabel);
    const cv::Mat crop = atlas_bgr(c.texels & cv::Rect(0, 0, atlas_bgr.cols, atlas_bgr.rows));
    const double scale = std::min((kTile - 8.0) / crop.cols, (kTile - 8.0) / crop.rows);
    cv::Mat tile;
    cv::resize(
        crop, tile,
        cv::Size(std::max(1, static_cast<int>(crop.cols * scale)), std::max(1, static_cast<int>(crop.rows * scale))), 0,
        0, cv::INTER_AREA);
    tile.copyTo(out(cv::Rect(x0 + 4, y0 + 4, tile.cols, tile.rows)));
    const auto m = static_cast<std::size_t>(c.marker);
    const bool warned = marker_warned(r, m);
    cv::rectangle(out, cv::Rect(x0 + 2, y0 + 2, kTile - 4, kTile - 4),
                  warned ? cv::Scalar(0, 0, 220) : cv::Scalar(160, 160, 160), warned ? 3 : 1);
    char label[64];
    std::snprintf(label, sizeof label, "#%zu  %.1f mm%s", m, r.check.markers[m].size_mm, warned ? "  (!)" : "");
    cv::putText(out, label, {x0 + 6, y0 + kTile + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                warned ? cv::Scalar(0, 0, 200) : cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace fabmark::fabrication
