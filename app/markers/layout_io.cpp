// SPDX-License-Identifier: MIT
#include "app/markers/layout_io.hpp"

#include <cmath>
#include <exception>
#include <opencv2/core.hpp>
#include <opencv2/core/persistence.hpp>
#include <string>
#include <vector>

#include "app/rig/yaml_file.hpp"
#include "platform/atomic_file.hpp"

namespace fabmark::markers {
namespace {

constexpr int kFormatVersion = 1;
constexpr std::size_t kMaxLayoutBytes = 16u << 20;
constexpr int kMaxMarkers = 4096;
// Stored distances must agree with the centres: a table edited by hand (or from
// another layout) would make identification match against the wrong model.
constexpr double kDistanceTolerance = 1e-3;  // mm

using T = yaml::KeyType;

constexpr yaml::Key kKeys[] = {
    {"format_version", T::integer, {}, "required", "must be 1"},
    {"mesh", T::text, {}, "required", "the mesh file or primitive (`cone`, `bunny`, a path) the layout belongs to"},
    {"units", T::text, {}, "none", "`mm` (informative)"},
    {"markers",
     T::map_list,
     {1, kMaxMarkers},
     "required",
     "one per marker, index = position in the sequence (the \"layout index\" `fabmark pose` prints)"},
    {"markers[i].centre", T::vector3, {}, "required", "marker centre on the surface"},
    {"markers[i].normal", T::vector3, {}, "required", "outward unit normal (norm within 1e-3 of 1)"},
    {"markers[i].tangent",
     T::vector3,
     {},
     "required",
     "in-plane orientation: the texture's +a axis, unit, perpendicular to the normal (within 1e-3)"},
    {"markers[i].size",
     T::number,
     {},
     "required",
     "s > 0, the ring's outer diameter; two markers whose centres are closer than the mean of their sizes overlap "
     "and are refused"},
    {"distances",
     T::matrix,
     {},
     "required",
     "n x n doubles: the inter-marker distances d_ij between the centres (paper section 3.3, Fig. 4), computed once "
     "when the layout is made; the reader recomputes them and rejects a table that differs by more than 1e-3 mm"},
};

void write_vec(cv::FileStorage& fs, const char* key, const Eigen::Vector3d& v) {
  fs << key << "[:" << v.x() << v.y() << v.z() << "]";
}

Status read_vec(const cv::FileNode& node, std::string_view name, std::size_t index, const char* key,
                Eigen::Vector3d& out) {
  const cv::FileNode n = node[key];
  if (n.empty() || !n.isSeq() || n.size() != 3) {
    return Status::error(ErrorCode::parse_error, "%.*s: markers[%zu].%s: expected a sequence of 3 numbers",
                         static_cast<int>(name.size()), name.data(), index, key);
  }
  for (int k = 0; k < 3; ++k) {
    const cv::FileNode e = n[k];
    if (!e.isReal() && !e.isInt()) {
      return Status::error(ErrorCode::parse_error, "%.*s: markers[%zu].%s[%d]: expected a number",
                           static_cast<int>(name.size()), name.data(), index, key, k);
    }
    out(k) = static_cast<double>(e);
    if (!std::isfinite(out(k))) {
      return Status::error(ErrorCode::parse_error, "%.*s: markers[%zu].%s[%d]: not finite",
                           static_cast<int>(name.size()), name.data(), index, key, k);
    }
  }
  return Status::ok();
}

Result<MarkerLayout> parse(const cv::FileStorage& fs, std::string_view name) {
  const int nl = static_cast<int>(name.size());
  const char* nm = name.data();
  MarkerLayout layout;
  const std::vector<const char*> top_keys = yaml::keys_under(kKeys, ""),
                                 marker_keys = yaml::keys_under(kKeys, "markers[i].");
  FABMARK_TRY(yaml::Fields(std::string(name), fs.root(), "").only_keys(top_keys));
  const cv::FileNode version = fs["format_version"];
  if (version.empty() || !version.isInt() || static_cast<int>(version) != kFormatVersion) {
    return Status::error(ErrorCode::parse_error, "%.*s: format_version: expected %d", nl, nm, kFormatVersion);
  }
  const cv::FileNode mesh = fs["mesh"];
  if (mesh.empty() || !mesh.isString() || static_cast<std::string>(mesh).empty()) {
    return Status::error(ErrorCode::parse_error, "%.*s: mesh: expected the mesh file or primitive name", nl, nm);
  }
  layout.mesh = static_cast<std::string>(mesh);
  const cv::FileNode markers = fs["markers"];
  if (markers.empty() || !markers.isSeq() || markers.size() == 0) {
    return Status::error(ErrorCode::parse_error, "%.*s: markers: expected a non-empty sequence of markers", nl, nm);
  }
  if (markers.size() > static_cast<std::size_t>(kMaxMarkers)) {
    return Status::error(ErrorCode::out_of_range, "%.*s: markers: %zu markers; at most %d", nl, nm, markers.size(),
                         kMaxMarkers);
  }
  for (std::size_t i = 0; i < markers.size(); ++i) {
    const cv::FileNode m = markers[static_cast<int>(i)];
    if (!m.isMap()) return Status::error(ErrorCode::parse_error, "%.*s: markers[%zu]: expected a map", nl, nm, i);
    FABMARK_TRY(yaml::Fields(std::string(name), m, "markers[" + std::to_string(i) + "]").only_keys(marker_keys));
    MarkerPlacement p;
    FABMARK_TRY(read_vec(m, name, i, "centre", p.centre));
    FABMARK_TRY(read_vec(m, name, i, "normal", p.normal));
    FABMARK_TRY(read_vec(m, name, i, "tangent", p.tangent));
    if (std::abs(p.normal.norm() - 1) > 1e-3) {
      return Status::error(ErrorCode::invalid_argument, "%.*s: markers[%zu].normal: expected a unit vector (norm %g)",
                           nl, nm, i, p.normal.norm());
    }
    if (std::abs(p.tangent.norm() - 1) > 1e-3 || std::abs(p.tangent.dot(p.normal)) > 1e-3) {
      return Status::error(ErrorCode::invalid_argument,
                           "%.*s: markers[%zu].tangent: expected a unit vector perpendicular to the normal", nl, nm, i);
    }
    p.normal.normalize();
    p.tangent = (p.tangent - p.tangent.dot(p.normal) * p.normal).normalized();
    const cv::FileNode size = m["size"];
    if (size.empty() || (!size.isReal() && !size.isInt()) || !(static_cast<double>(size) > 0) ||
        !std::isfinite(static_cast<double>(size))) {
      return Status::error(ErrorCode::parse_error, "%.*s: markers[%zu].size: expected a positive number (mm)", nl, nm,
                           i);
    }
    p.size = static_cast<double>(size);
    layout.markers.push_back(p);
  }
  layout.compute_distances();
  // Printed rings that overlap are not two markers (a duplicated entry, a hand edit).
  for (std::size_t i = 0; i < layout.markers.size(); ++i) {
    for (std::size_t j = i + 1; j < layout.markers.size(); ++j) {
      const double apart = layout.distances(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      const double need = (layout.markers[i].size + layout.markers[j].size) / 2;
      if (apart < need) {
        return Status::error(ErrorCode::invalid_argument,
                             "%.*s: markers[%zu] and markers[%zu] overlap: centres %.3g mm apart, their rings need "
                             "%.3g mm",
                             nl, nm, i, j, apart, need);
      }
    }
  }
  const cv::FileNode dist = fs["distances"];
  if (dist.empty() || !dist.isMap()) {
    return Status::error(ErrorCode::parse_error, "%.*s: distances: expected an opencv-matrix", nl, nm);
  }
  const int n = static_cast<int>(layout.markers.size());
  if (!yaml::opencv_matrix_is_sound(dist, static_cast<std::size_t>(n) * static_cast<std::size_t>(n))) {
    return Status::error(ErrorCode::invalid_argument,
                         "%.*s: distances: expected an opencv-matrix of %d x %d numbers (rows, cols, dt: d, data) for "
                         "%d markers",
                         nl, nm, n, n, n);
  }
  cv::Mat stored;
  dist >> stored;
  if (stored.rows != n || stored.cols != n || stored.channels() != 1) {
    return Status::error(ErrorCode::invalid_argument, "%.*s: distances: expected %d x %d for %d markers, got %d x %d",
                         nl, nm, n, n, n, stored.rows, stored.cols);
  }
  stored.convertTo(stored, CV_64F);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double want = layout.distances(i, j), got = stored.at<double>(i, j);
      if (!(std::abs(want - got) <= kDistanceTolerance)) {
        return Status::error(ErrorCode::invalid_argument,
                             "%.*s: distances(%d, %d) = %g mm but the marker centres are %g mm apart", nl, nm, i, j,
                             got, want);
      }
    }
  }
  return layout;
}

}  // namespace

std::span<const yaml::Key> layout_file_keys() { return kKeys; }

std::string layout_file_table() { return yaml::key_table(kKeys); }

Result<std::string> encode_layout(const MarkerLayout& layout) {
  MarkerLayout copy = layout;
  if (copy.distances.rows() != static_cast<Eigen::Index>(copy.markers.size())) copy.compute_distances();
  try {
    cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    fs << "format_version" << kFormatVersion;
    fs << "mesh" << copy.mesh;
    fs << "units"
       << "mm";
    fs << "markers"
       << "[";
    for (const auto& m : copy.markers) {
      fs << "{";
      write_vec(fs, "centre", m.centre);
      write_vec(fs, "normal", m.normal);
      write_vec(fs, "tangent", m.tangent);
      fs << "size" << m.size;
      fs << "}";
    }
    fs << "]";
    const int n = static_cast<int>(copy.markers.size());
    cv::Mat d(n, n, CV_64F);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) d.at<double>(i, j) = copy.distances(i, j);
    fs << "distances" << d;
    return fs.releaseAndGetString();
  } catch (const cv::Exception& e) {  // OpenCV reports through exceptions; we do not
    return Status::error(ErrorCode::internal, "layout: cv::FileStorage: %s", e.what());
  }
}

Status write_layout(const std::string& path, const MarkerLayout& layout) {
  auto text = encode_layout(layout);
  if (!text) return Status(text.status()).prefix("%s: ", path.c_str());
  return write_file_atomic(path, std::string_view(*text));
}

Result<MarkerLayout> parse_layout(std::string_view text, std::string_view name) {
  if (const std::size_t bad = yaml::first_non_text_line(text); bad > 0) {
    return Status::error(ErrorCode::parse_error,
                         "%.*s: line %zu: not text (a control character or a byte that is not UTF-8)",
                         static_cast<int>(name.size()), name.data(), bad);
  }
  if (const std::size_t bad = yaml::misplaced_directive_line(text); bad > 0) {
    return Status::error(ErrorCode::parse_error, "%.*s: line %zu: a '%%' directive is allowed on the first line only",
                         static_cast<int>(name.size()), name.data(), bad);
  }
  const std::string owned(text);
  FABMARK_TRY(yaml::opencv_parse_ends(owned, name));
  try {
    const cv::FileStorage fs(owned, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) {
      return Status::error(ErrorCode::parse_error, "%.*s: not a YAML file", static_cast<int>(name.size()), name.data());
    }
    return parse(fs, name);
  } catch (const cv::Exception& e) {
    return Status::error(ErrorCode::parse_error, "%.*s: %s", static_cast<int>(name.size()), name.data(), e.what());
  } catch (const std::exception& e) {
    // Found by fuzz_layout_reader: OpenCV's parser lets a std::length_error out of
    // some malformed files.
    return Status::error(ErrorCode::parse_error, "%.*s: YAML the parser cannot read (%s)",
                         static_cast<int>(name.size()), name.data(), e.what());
  }
}

Result<MarkerLayout> read_layout(const std::string& path) {
  auto text = read_file(path, kMaxLayoutBytes);
  if (!text) return text.status();
  return parse_layout(*text, path);
}

}  // namespace fabmark::markers
