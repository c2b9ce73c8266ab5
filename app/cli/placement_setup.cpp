// SPDX-License-Identifier: MIT
#include "app/cli/placement_setup.hpp"

#include "app/cli/rig_option.hpp"

#include <cmath>
#include <cstdio>
#include <thread>

#include "app/markers/paper_objects.hpp"
#include "app/markers/spread.hpp"

namespace fabmark::cli {

const std::set<std::string>& placement_option_names() {
  static const std::set<std::string> names = {
      "object",      "rig",           "bunny",    "viewpoints",   "size-min", "size-max", "markers-min",
      "markers-max", "markers-start", "n-seed",   "n-family",     "n-loop",   "seed",     "threads",
      "appearance",  "min-visible",   "tilt-max", "diameter-min", "minor-min"};
  return names;
}

const char* placement_option_help() {
  return "  --object cone|bunny|MESH[,...]  objects (several: layouts no object can be mistaken for another)\n"
         "  --seed N (1)  --n-seed N (1000)  --n-family N (500)  --n-loop N (3000)   the paper's MGG parameters\n"
         "  --markers-min N (15)  --markers-max N (25)  --markers-start N (20)\n"
         "  --size-min MM (8)  --size-max MM (14)   marker ring diameters\n"
         "  --viewpoints N (240)  --threads N (cores)  --rig RIG.yaml  --bunny PLY\n"
         "  --appearance naive|smoothing|covering (naive)   for the faithful check's renders\n"
         "  --tilt-max DEG (65)  --diameter-min PX (16)  --minor-min PX (12)   the fast model's detectability\n"
         "  --min-visible N (3)   markers both cameras must see for the fast model to call a viewpoint valid\n";
}

Result<PlacementOptions> read_placement_options(const Args& args) {
  PlacementOptions o;
  auto world = virtual_world_option(args);
  if (!world) return world.status();
  o.rig = *world;
  const std::string list = args.get("object", "bunny");
  for (std::size_t a = 0; a <= list.size();) {
    const std::size_t b = std::min(list.find(',', a), list.size());
    if (b > a) o.objects.push_back(list.substr(a, b - a));
    a = b + 1;
  }
  if (o.objects.empty()) return Status::error(ErrorCode::invalid_argument, "--object: name at least one object");
  o.bunny_ply = bunny_ply(args);
  auto integer = [&](const char* name, long long fallback, long long lo, long long hi, int& out) -> Status {
    auto v = args.integer(name, fallback, lo, hi);
    if (!v) return v.status();
    out = static_cast<int>(*v);
    return Status::ok();
  };
  auto number = [&](const char* name, double fallback, double lo, double hi, double& out) -> Status {
    auto v = args.number(name, fallback, lo, hi);
    if (!v) return v.status();
    out = *v;
    return Status::ok();
  };
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  double tilt_deg = 65;
  long long seed = 1;
  if (auto s = args.integer("seed", 1, 0, (1LL << 62)); s)
    seed = *s;
  else
    return s.status();
  o.mgg.seed = static_cast<std::uint64_t>(seed);
  o.faithful.seed = static_cast<std::uint64_t>(seed) * 7919 + 1;
  for (Status s :
       {integer("viewpoints", 240, 1, 4096, o.views.count), integer("n-seed", 1000, 2, 1000000, o.mgg.n_seed),
        integer("n-family", 500, 1, 100000, o.mgg.n_family), integer("n-loop", 3000, 0, 10000000, o.mgg.n_loop),
        integer("markers-min", 15, 3, 64, o.mgg.markers_min), integer("markers-max", 25, 3, 64, o.mgg.markers_max),
        integer("markers-start", 20, 3, 64, o.mgg.markers_start), integer("threads", cores, 1, 256, o.threads),
        number("size-min", 8, 1, 100, o.sites.size_min_mm), number("size-max", 14, 1, 100, o.sites.size_max_mm),
        integer("min-visible", 3, 3, 64, o.fast.min_markers), number("tilt-max", 65, 10, 89, tilt_deg),
        number("diameter-min", 16, 4, 500, o.detect.min_diameter_px),
        number("minor-min", 12, 2, 500, o.detect.min_minor_px)})
    if (!s) return s;
  o.detect.max_tilt_rad = tilt_deg * 3.14159265358979 / 180;
  if (o.sites.size_max_mm < o.sites.size_min_mm)
    return Status::error(ErrorCode::invalid_argument, "--size-max %.1f is below --size-min %.1f", o.sites.size_max_mm,
                         o.sites.size_min_mm);
  if (args.has("appearance") && !markers::parse_appearance(args.get("appearance", ""), o.faithful.appearance))
    return Status::error(ErrorCode::invalid_argument, "--appearance %s: expected naive, smoothing or covering",
                         args.get("appearance", "").c_str());
  return o;
}

Result<std::unique_ptr<PlacementObject>> prepare_placement_object(const std::string& name,
                                                                  const PlacementOptions& options) {
  auto obj = std::make_unique<PlacementObject>();
  obj->name = name;
  auto mesh = markers::load_object(name, options.bunny_ply);
  if (!mesh) return mesh.status();
  obj->mesh = std::move(*mesh);
  auto sites = placement::make_candidate_sites(obj->mesh, name, options.sites);
  if (!sites) return sites.status();
  obj->sites = std::move(*sites);
  obj->views = placement::make_viewpoints(options.rig.ir, options.rig.working_centre_left,
                                          obj->mesh.bounds().centre().cast<double>(), options.views);
  obj->table = std::make_unique<placement::VisibilityTable>(obj->mesh, obj->sites, obj->views, options.rig.ir,
                                                            options.detect, options.threads);
  obj->model = std::make_unique<placement::FastModel>(obj->sites, *obj->table, options.fast);
  std::fprintf(stderr, "%s: %zu candidate sites (%.0f-%.0f mm markers), %zu viewpoints\n", name.c_str(),
               obj->sites.sites.size(), options.sites.size_min_mm, options.sites.size_max_mm, obj->views.size());
  return obj;
}

Result<markers::MarkerLayout> spread_baseline(const PlacementObject& object, const PlacementOptions& options,
                                              int markers, double size_mm) {
  markers::SpreadConfig sc;
  sc.markers = markers;
  Result<markers::MarkerLayout> spread =
      Status::error(ErrorCode::invalid_argument, "no marker size from %.1f mm down to --size-min %.1f mm",
                    std::round(size_mm * 2) / 2, options.sites.size_min_mm);
  for (double size = std::round(size_mm * 2) / 2; size >= options.sites.size_min_mm - 1e-9; size -= 0.5) {
    sc.size_mm = size;
    spread = markers::spread_markers(object.mesh, object.name, sc);
    if (spread) break;
  }
  return spread;
}

}  // namespace fabmark::cli
