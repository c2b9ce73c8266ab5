// SPDX-License-Identifier: MIT
// `fabmark run`: the appliance on the virtual rig. The cone moves along a
// trajectory; the real-time loop tracks it from the simulated IR pair and drives
// the simulated projector. A live status line, then a report folder.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <vector>

#include "app/cli/args.hpp"
#include "app/cli/commands.hpp"
#include "app/cli/compensation_report.hpp"
#include "app/cli/hardware_appliance.hpp"
#include "app/cli/rig_option.hpp"
#include "app/cli/run_report.hpp"
#include "app/cli/texture_option.hpp"
#include "app/cli/world_report.hpp"
#include "app/eval/virtual_appliance.hpp"
#include "app/image/image_io.hpp"
#include "platform/atomic_file.hpp"
#include "platform/file_kind.hpp"

namespace fabmark::cli {
namespace {

std::atomic<bool>* stop_flag() {
  // Signal handlers can reach only static storage; this is the one place.
  static std::atomic<bool> flag{false};
  return &flag;
}
extern "C" void on_stop_signal(int) { stop_flag()->store(true); }

int usage() {
  std::fprintf(
      stderr,
      "usage: fabmark run [--seconds N] [--out DIR [--force]] [--json] [--rate HZ] [--rig RIG.yaml] [--layout L.yaml]\n"
      "                   [--appearance naive|smoothing|covering] [--seed N] [--compensation]\n"
      "                   [--speed MM_PER_S] [--spin DEG_PER_S] [--no-predict] [--hand MM]\n"
      "                   [--texture rainbow|brick|giraffe|cheetah|checker|uniform|IMAGE|MTL|OBJ] [--specular K]\n"
      "                   [--viewer X,Y,Z] [--further-objects B.yaml[,C.yaml,...]]\n"
      "  Runs the appliance for N seconds (default 10): on the devices of RIG.yaml when it has a\n"
      "  'devices' section (--layout: the printed object's markers), else on the virtual rig with the cone moving,\n"
      "  prints a live status line, and writes a report to DIR (default fabmark-run; a DIR that exists and\n"
      "  is not empty is refused unless --force, which replaces its files). The projector\n"
      "  paints a cross-hair on every marker at the estimated pose; --compensation runs the closed-loop\n"
      "  radiometric compensation instead (slow here: the simulated RGB camera renders on the CPU).\n"
      "  --texture chooses what the compensation shows on the object (and turns it on): a procedural\n"
      "  pattern, or a picture (.png/.jpg/.jpeg, or the map_Kd of an .mtl/.obj's material, relative to it)\n"
      "  mapped by the mesh's texture coordinates (the cone has them); --specular K in [0, 1] adds a\n"
      "  highlight, lit by the projector and seen from --viewer X,Y,Z (mm, rig frame = IR-left camera;\n"
      "  default: an eye at the projector). Each pose is predicted to the vblank that shows it\n"
      "  (--no-predict: the pose at the IR exposure). --further-objects tracks up to three more printed\n"
      "  objects beside the first, each by its layout file (its 'mesh' names it), with cross-hairs on each.\n"
      "  On the virtual rig --speed and --spin move the cone faster (its centre peaking at MM_PER_S), and\n"
      "  the report gives the misregistration on the object at exposure and when shown, with and without\n"
      "  prediction. --hand MM puts a forearm of radius MM 150 mm in front of the cone, sweeping across\n"
      "  it every 4 s: the IR cameras lose the markers behind it, the RGB camera sees it lit.\n");
  return 2;
}

// The IR pair at one instant with what the tracker found drawn on it: green
// circles on detections, red crosses at the layout's markers reprojected with the
// estimated pose.
// The tracker and the reprojection use the rig file's calibration (`calibrated`),
// as the appliance does; the simulator only renders the pair.
Status write_ir_snapshot(const std::string& dir, sim::SimRig& sim, const sim::Scene& scene, double t,
                         const geometry::StereoPair& calibrated) {
  sim::VirtualRig& world = sim.world();
  world.set_exposure(scene.trajectory, t);
  cv::Mat left, right;
  world.render_ir_pair(true, 12345, left, right);
  cv::Mat l8 = left, r8 = right;
  if (left.depth() != CV_8U) {
    left.convertTo(l8, CV_8U, 255.0 / 1023);
    right.convertTo(r8, CV_8U, 255.0 / 1023);
  }
  registration::Registration reg(calibrated, scene.layout, {});
  const auto& est = reg.estimate(l8, r8);
  markers::MarkerDetector detector({}, l8.cols, l8.rows);
  const cv::Mat* images[2] = {&l8, &r8};
  const char* names[2] = {"ir_left.png", "ir_right.png"};
  for (int k = 0; k < 2; ++k) {
    cv::Mat bgr;
    cv::cvtColor(*images[k], bgr, cv::COLOR_GRAY2BGR);
    for (const auto& d : detector.detect(*images[k])) {
      cv::circle(bgr, cv::Point2d(d.centre.x(), d.centre.y()), static_cast<int>(d.diameter_px / 2 + 4),
                 cv::Scalar(60, 220, 60), 2, cv::LINE_AA);
    }
    if (est.status == registration::PoseStatus::ok) {
      const geometry::RigidTransform to_cam = k == 0 ? est.pose : calibrated.right_from_left * est.pose;
      const auto& cam = k == 0 ? calibrated.left : calibrated.right;
      for (const auto& m : scene.layout.markers) {
        const auto p = cam.project(to_cam.apply(m.centre));
        if (!p || (to_cam.R * m.normal).dot(to_cam.apply(m.centre)) >= 0) continue;
        cv::drawMarker(bgr, cv::Point2d(p->x(), p->y()), cv::Scalar(40, 40, 230), cv::MARKER_CROSS, 14, 1, cv::LINE_AA);
      }
    }
    char caption[160];
    std::snprintf(caption, sizeof caption, "%s  t=%.2fs  pose: %s, %d markers, %.2f px",
                  k == 0 ? "IR left" : "IR right", t, registration::to_string(est.status),
                  static_cast<int>(reg.markers_used().size()), est.reprojection_px);
    cv::putText(bgr, caption, {20, 40}, cv::FONT_HERSHEY_SIMPLEX, 0.9, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
    FABMARK_TRY(image::write_image(dir + "/" + names[k], bgr));
  }
  return Status::ok();
}

// The numbers both rigs report from the loop's own counters.
RunSummary loop_summary(const pipeline::ApplianceStats& st, double elapsed, double rate_hz) {
  RunSummary summary;
  summary.seconds = elapsed;
  summary.frames = st.frames_presented;
  summary.rate_hz = rate_hz;
  summary.fps = static_cast<double>(st.frames_presented) / elapsed;
  summary.pairs_per_s = static_cast<double>(st.pairs_captured) / elapsed;
  summary.frame_ms_p50 = st.work_ms.percentile_ms(0.5);
  summary.frame_ms_p99 = st.work_ms.percentile_ms(0.99);
  summary.latency_ms_p50 = st.latency_ms.percentile_ms(0.5);
  summary.latency_ms_p99 = st.latency_ms.percentile_ms(0.99);
  summary.jitter_ms_p99 = st.period_jitter_ms.percentile_ms(0.99);
  summary.deadline_misses = st.deadline_misses;
  summary.frames_missed = st.frames_missed;
  summary.steady_state_allocations = st.steady_state_allocations;
  summary.steady_state_frames = st.steady_state_frames;
  summary.realtime_note = st.realtime_note;
  summary.camera_rate_hz = static_cast<double>(st.rgb_frames) / elapsed;
  summary.rgb_latency_ms_p50 = st.rgb_latency_ms.percentile_ms(0.5);
  summary.rgb_latency_ms_p99 = st.rgb_latency_ms.percentile_ms(0.99);
  return summary;
}

// The appliance on the rig file's devices: the same loop, a status line without
// truth (a real rig has none), the summary in the report folder.
int run_on_devices(rig::RigFile file, const std::string& rig_name, const std::string& layout, double seconds,
                   double rate, const std::string& out, bool json, bool compensation, markers::Appearance appearance,
                   const TextureChoice& texture, const std::vector<std::string>& further_layouts) {
  HardwareApplianceOptions o;
  o.rig = std::move(file);
  o.rig_name = rig_name;
  o.layout_path = layout;
  o.further_layout_paths = further_layouts;
  o.compensation = compensation;
  o.appearance = appearance;
  o.texture = texture.texture;
  o.textures = texture.library;
  o.rate_hz = rate;
  pipeline::ApplianceConfig config;
  auto built = HardwareAppliance::create(o, config);
  if (!built) {
    std::fprintf(stderr, "fabmark run: %s\n", built.status().c_str());
    return 1;
  }
  HardwareAppliance& h = **built;
  std::fprintf(stderr, "fabmark run: devices of %s, %zu markers, %.1f Hz for %.1f s\n%s", rig_name.c_str(),
               h.layout().markers.size(), h.rate_hz(), seconds, h.devices().summary().c_str());
  pipeline::Appliance& appliance = h.appliance();
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  const auto frames = static_cast<std::uint64_t>(seconds * h.rate_hz());
  Status result = Status::ok();
  const MonoNs t0 = monotonic_now_ns();
  std::thread loop([&] { result = appliance.run(*stop_flag(), frames); });
  std::atomic<bool>& stop = *stop_flag();
  while (true) {
    const timespec ts{0, 250'000'000};
    nanosleep(&ts, nullptr);
    const double el = ns_to_ms(monotonic_now_ns() - t0) / 1000;
    pipeline::PoseSample pose;
    const bool have = appliance.latest_pose(pose);
    const std::uint64_t presented = appliance.progress();
    std::fprintf(stderr, "\r  %5.1f s  %5.1f fps  pose %s  markers %2d  misses %llu   ", el,
                 static_cast<double>(presented) / el,
                 have ? (pose.state == pipeline::TrackState::held ? "held " : "track") : "none ",
                 have ? pose.markers : 0, static_cast<unsigned long long>(appliance.stats().deadline_misses));
    if (presented >= frames || stop.load() || el > seconds * 3 + 5) break;
  }
  stop = true;
  loop.join();
  std::fprintf(stderr, "\n");
  if (!result) {
    std::fprintf(stderr, "fabmark run: the appliance stopped: %s\n", result.c_str());
    return 1;
  }
  const double elapsed = ns_to_ms(monotonic_now_ns() - t0) / 1000;
  const auto& st = appliance.stats();
  RunSummary summary = loop_summary(st, elapsed, h.rate_hz());
  summary.tracked_fraction =
      st.pairs_captured > 0 ? static_cast<double>(st.objects_tracked[0]) / static_cast<double>(st.pairs_captured) : 0;
  // On devices there is no truth: each further object's share of tracked pairs alone.
  for (std::size_t k = 1; k < h.layouts().size() && k < pipeline::kMaxObjects; ++k)
    summary.further.push_back({further_layouts[k - 1],
                               st.pairs_captured > 0
                                   ? static_cast<double>(st.objects_tracked[k]) / static_cast<double>(st.pairs_captured)
                                   : 0,
                               -1, 0});
  for (const Status& s : {write_file_atomic(out + "/summary.txt", summary_text(summary)),
                          write_file_atomic(out + "/summary.json", summary_json(summary) + "\n")}) {
    if (!s) {
      std::fprintf(stderr, "fabmark run: %s\n", s.c_str());
      return 1;
    }
  }
  if (json) {
    std::printf("%s\n", summary_json(summary).c_str());
  } else {
    std::printf("%s  report: %s/ (summary.txt summary.json)\n", summary_text(summary).c_str(), out.c_str());
  }
  return 0;
}

}  // namespace

int cmd_run(int argc, char** argv) {
  auto args = Args::parse(argc, argv, 0, {"json", "compensation", "no-predict", "force"});
  if (!args) {
    std::fprintf(stderr, "fabmark run: %s\n", args.status().c_str());
    return usage();
  }
  if (!args->positional().empty()) return usage();
  if (Status s = args->reject_unknown({"seconds", "out", "json", "rate", "rig", "layout", "appearance", "seed",
                                       "compensation", "speed", "spin", "no-predict", "texture", "specular", "viewer",
                                       "force", "hand", "further-objects"});
      !s) {
    std::fprintf(stderr, "fabmark run: %s\n", s.c_str());
    return usage();
  }
  auto seconds = args->number("seconds", 10, 0.5, 86400);
  auto rate = args->number("rate", 0, 1, 1000);  // absent (0): the rig's own rate
  auto seed = args->integer("seed", 1, 0, 1LL << 62);
  auto speed = args->number("speed", 0, 0, 5000);
  auto spin = args->number("spin", 0, -1440, 1440);
  auto hand = args->number("hand", 0, 0, 100);  // a forearm's radius, mm; 0: none
  for (const Status& s :
       {seconds.status(), rate.status(), seed.status(), speed.status(), spin.status(), hand.status()}) {
    if (!s) {
      std::fprintf(stderr, "fabmark run: %s\n", s.c_str());
      return 2;
    }
  }
  auto texture = texture_option(*args);
  if (!texture) {
    std::fprintf(stderr, "fabmark run: %s\n", texture.status().c_str());
    return 2;
  }
  // The report folder before the work: calibrating the virtual rig and the run
  // take minutes, and an earlier run's report is not replaced unless asked.
  const std::string out = args->get("out", "fabmark-run");
  if (Status s = prepare_report_folder(out, args->has("force")); !s) {
    std::fprintf(stderr, "fabmark run: %s\n", s.c_str());
    return 2;
  }
  // Choosing a texture is asking for it on the object: the compensated projection.
  const bool compensation =
      args->has("compensation") || args->has("texture") || args->has("specular") || args->has("viewer");
  markers::Appearance appearance = markers::Appearance::naive;
  if (args->has("appearance") && !markers::parse_appearance(args->get("appearance", ""), appearance)) {
    std::fprintf(stderr, "fabmark run: --appearance: expected naive, smoothing or covering\n");
    return 2;
  }
  // The appliance's calibration: the rig file, or the virtual rig as calibration on
  // the rig measured it (never the simulator's truth, unless asked: --rig perfect).
  auto chosen = appliance_rig_option(*args, true);
  if (!chosen) {
    std::fprintf(stderr, "fabmark run: %s\n", chosen.status().c_str());
    return 1;
  }
  auto file = Result<rig::RigFile>(std::move(chosen->file));
  const std::string rig_name = chosen->name;
  if (file->devices) {
    return run_on_devices(std::move(*file), rig_name, args->get("layout", ""), *seconds, *rate, out, args->has("json"),
                          compensation, appearance, *texture, split_list(args->get("further-objects", "")));
  }
  auto desc = Result<rig::VirtualWorld>(rig::virtual_world(*file));
  if (*rate > 0) desc->frame_rate_hz = *rate;
  eval::VirtualApplianceOptions options;
  options.rig = std::move(*file);
  options.rig_name = rig_name;
  options.rate_hz = desc->frame_rate_hz;
  options.layout_path = args->get("layout", "");
  options.seconds = *seconds;
  options.seed = static_cast<std::uint64_t>(*seed);
  options.appearance = appearance;
  options.speed_mm_s = *speed;
  options.spin_deg_s = *spin;
  options.hand_radius_mm = *hand;
  options.further_layouts = split_list(args->get("further-objects", ""));
  options.compensation = compensation;
  options.texture = texture->texture;
  options.textures = texture->library;
  const bool json = args->has("json");
  pipeline::ApplianceConfig config;
  config.frame_rate_hz = desc->frame_rate_hz;
  config.predict = !args->has("no-predict");
  const auto frames = static_cast<std::uint64_t>(*seconds * desc->frame_rate_hz);
  // Counted from frame 30 (start-up and first-frame work done) to the end: a run
  // the machine cannot keep at its rate closes the window when it stops.
  config.allocation_window_start = std::min<std::uint64_t>(30, frames / 4);
  config.allocation_window_frames =
      frames > config.allocation_window_start + 2 ? frames - config.allocation_window_start - 2 : 0;
  auto built = eval::VirtualAppliance::create(options, config);
  if (!built) {
    std::fprintf(stderr, "fabmark run: %s\n", built.status().c_str());
    return 1;
  }
  eval::VirtualAppliance& v = **built;
  sim::SimRig& sim = v.sim();
  const sim::Scene* scene = &v.scene();
  eval::TruthProbe& probe = v.probe();
  probe.score_projection_with(v.projection_geometry());
  pipeline::Appliance& appliance = v.appliance();
  std::fprintf(stderr,
               "fabmark run: virtual rig (2 IR cameras 1280x960, projector 1280x800), %s with %zu markers (%s), "
               "%.0f Hz for %.1f s\n",
               scene->object.c_str(), scene->layout.markers.size(), markers::to_string(scene->appearance),
               desc->frame_rate_hz, *seconds);

  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  Status result = Status::ok();
  const MonoNs t0 = monotonic_now_ns();
  std::thread loop([&] { result = appliance.run(*stop_flag(), frames); });
  std::atomic<bool>& stop = *stop_flag();
  std::uint64_t shown = 0;
  while (true) {
    const timespec ts{0, 250'000'000};
    nanosleep(&ts, nullptr);
    const auto& st = appliance.stats();
    const double el = ns_to_ms(monotonic_now_ns() - t0) / 1000;
    pipeline::PoseSample pose;
    const bool have = appliance.latest_pose(pose);
    const std::uint64_t presented = sim.projector().flips();
    char comp[32] = "off";
    if (v.compensation() != nullptr) std::snprintf(comp, sizeof comp, "%5.1f", v.compensation()->last_error());
    std::fprintf(stderr,
                 "\r  %5.1f s  %5.1f fps  pairs %5.1f/s  pose %s  err %5.2f mm  markers %2d  compensation %s  "
                 "misses %llu   ",
                 el, static_cast<double>(presented) / el, static_cast<double>(probe.count()) / el,
                 have ? (pose.state == pipeline::TrackState::held ? "held " : "track") : "none ", probe.last_error(),
                 have ? pose.markers : 0, comp, static_cast<unsigned long long>(st.deadline_misses));
    shown = presented;
    // The run lasts --seconds, or the frames of it at the rate, whichever is first.
    if (presented >= frames || stop.load() || el >= *seconds) break;
  }
  (void)shown;
  stop = true;
  loop.join();
  const double elapsed = ns_to_ms(monotonic_now_ns() - t0) / 1000;
  std::fprintf(stderr, "\n");
  if (!result) {
    std::fprintf(stderr, "fabmark run: the appliance stopped: %s\n", result.c_str());
    return 1;
  }
  const auto& st = appliance.stats();
  RunSummary summary = loop_summary(st, elapsed, desc->frame_rate_hz);
  const std::vector<float> errors = probe.errors();
  double sum = 0;
  int n = 0;
  for (float e : errors) {
    if (e >= 0) {
      sum += e;
      ++n;
    }
  }
  summary.pose_error_mm_mean = n > 0 ? sum / n : -1;
  summary.tracked_fraction = errors.empty() ? 0 : static_cast<double>(n) / static_cast<double>(errors.size());
  if (v.compensation() != nullptr) {
    summary.compensation_error_mean = v.compensation()->mean_error();
    const compensation::SurfaceTexture& shown = v.compensation()->texture();
    summary.texture = shown.image >= 0 && texture->library != nullptr ? texture->library->image_path(shown.image)
                                                                      : compensation::to_string(shown.pattern);
    summary.rgb_paired = v.compensation()->paired_frames();
    summary.rgb_unpaired = v.compensation()->unpaired_frames();
  }
  summary.misregistration_exposure_mm = eval::mean_scored(probe.misregistration_mm());
  summary.misregistration_photon_mm = eval::mean_scored(v.photon().photon_mm());
  summary.misregistration_predicted_mm = eval::mean_scored(v.photon().photon_predicted_mm());
  summary.predicted = config.predict;
  const auto further = probe.further_scores();
  for (std::size_t k = 0; k < further.size() && k < v.further_objects().size(); ++k) {
    const auto& f = further[k];
    summary.further.push_back({options.further_layouts[k] + " (" + v.further_objects()[k] + ")",
                               f.frames > 0 ? static_cast<double>(f.tracked) / static_cast<double>(f.frames) : 0,
                               f.tracked > 0 ? f.error_sum_mm / static_cast<double>(f.tracked) : -1, f.wrong});
  }
  // Before the report's snapshot renders the IR pair again: what the run's cameras did.
  // The RGB camera runs with the default timing (eval/virtual_appliance.cpp).
  summary.world_json = world_json(v.world(), v.scene().trajectory, sim.world().moving(),
                                  v.compensation() != nullptr ? 1e3 * sim::RgbCameraTiming{}.exposure_s : 0.0);

  // Report folder (after the loop: nothing here touches the real-time path).
  std::vector<Status> writes;
  writes.push_back(write_ir_snapshot(out, sim, *scene, *seconds / 2, v.calibration().ir));
  {
    cv::Mat bgr;
    cv::cvtColor(sim.projector().front(), bgr, cv::COLOR_BGRA2BGR);
    writes.push_back(image::write_image(out + "/projector.png", bgr));
  }
  if (v.compensation() != nullptr) {
    cv::Mat bgr;
    cv::cvtColor(v.compensation()->target(), bgr, cv::COLOR_RGB2BGR);
    writes.push_back(image::write_image(out + "/target.png", bgr));
    cv::cvtColor(v.compensation()->capture(), bgr, cv::COLOR_RGB2BGR);
    writes.push_back(image::write_image(out + "/rgb_capture.png", bgr));
    auto pictures = write_compensation_report(out, v, summary.camera_rate_hz);
    if (pictures) {
      summary.uncompensated_error = pictures->uncompensated_error;
      summary.compensated_error = pictures->compensated_error;
    } else {  // a run too short for an RGB frame of the object: the rest of the report stands
      std::fprintf(stderr, "fabmark run: no compensation pictures: %s\n", pictures.status().c_str());
    }
  }
  writes.push_back(image::write_image(out + "/pose_error.png",
                                      plot_series(errors, "pose error per IR pair", "mm", summary.pairs_per_s)));
  writes.push_back(write_file_atomic(out + "/summary.txt", summary_text(summary)));
  writes.push_back(write_file_atomic(out + "/summary.json", summary_json(summary) + "\n"));
  for (const Status& s : writes) {
    if (!s) {
      std::fprintf(stderr, "fabmark run: %s\n", s.c_str());
      return 1;
    }
  }
  if (json) {
    std::printf("%s\n", summary_json(summary).c_str());
  } else {
    std::printf(
        "%s  report: %s/ (ir_left.png ir_right.png projector.png pose_error.png%s summary.txt summary.json)\n",
        summary_text(summary).c_str(), out.c_str(),
        v.compensation() != nullptr ? " compensation.png compensation_error.png target.png rgb_capture.png" : "");
  }
  return 0;
}

}  // namespace fabmark::cli
