// SPDX-License-Identifier: MIT
// The loop's render + compensate stage (paper section 3.4): renders the model at
// the estimated pose in the RGB camera's view (the target C of the chosen texture,
// d(t) and the surface keys), runs one closed-loop compensation step against the
// RGB camera's last capture, and writes the projector frame (XRGB8888). observe()
// keeps the capture for the next step and measures how far it was from C.
// Everything is allocated at creation; project() and observe() allocate nothing.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include <atomic>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "app/compensation/compensator.hpp"
#include "app/compensation/target_appearance.hpp"
#include "app/pipeline/lit_rows.hpp"
#include "app/pipeline/stages.hpp"
#include "app/render/scene_object.hpp"
#include "app/render/surface_renderer.hpp"
#include "platform/mailbox.hpp"
#include "platform/period_stats.hpp"

namespace fabmark::pipeline {

struct CompensationStageConfig {
  geometry::PinholeCamera rgb;  // the RGB camera, coaxial with the projector
  geometry::RigidTransform rgb_from_left;
  compensation::CompensatorOptions options;
  // What is shown on the object (its z range is fitted to the mesh at creation);
  // change it while running with CompensationStage::choose_texture.
  compensation::SurfaceTexture texture;
  // The images texture.image may name (loaded off the frame path; more may be
  // loaded while the stage runs). The stage holds it for as long as it lives, so a
  // slot it shows is never freed under it. Null: procedural textures only.
  std::shared_ptr<const compensation::TextureLibrary> textures;
  // What was printed: with a layout, A(0) under each pixel is the printed
  // reflectance (the appearance's nominal optics) rendered at the pose, so the loop
  // starts with the markers it printed instead of a white object.
  markers::MarkerLayout layout;
  markers::Appearance appearance = markers::Appearance::naive;
  // Linear light to the byte the projector needs for it, per channel (the measured
  // response inverted, rig::linearising_table); empty: the projector is linear.
  std::optional<std::array<std::array<std::uint8_t, 256>, 3>> linearise;
  // Where the learnt A lives when the object moves (paper section 3.4 keeps it per
  // camera pixel):
  //  - surface (the default): on the object only, in model-space voxels (a hash of
  //    2^atlas_capacity_log2). Each RGB frame is paired with the projector frame(s)
  //    on screen during its exposure (timestamps: presented() records each vblank)
  //    and the pose of that moment, and A is learnt there; every projector frame
  //    takes A at the pose it is drawn for. Neither the camera's latency nor its
  //    rate (it may run slower than the projector) puts A on the wrong point.
  //  - camera_reset: per camera pixel, reset where the surface under the pixel
  //    changed; each capture is taken as the view of the last projection.
  //  - model_atlas: as camera_reset, with A kept in model space as well, fetched
  //    when a pixel's surface changes.
  //  - camera_kept: per camera pixel never reset (the paper taken literally).
  enum class ReflectanceMemory : std::uint8_t { surface, camera_reset, model_atlas, camera_kept };
  ReflectanceMemory memory = ReflectanceMemory::surface;
  int atlas_capacity_log2 = 21;
  // The RGB camera's exposure length, where its frames do not say (FrameView::exposure_ns = 0).
  MonoNs rgb_exposure_ns = 0;
  // Further printed objects compensated in the same frame (up to kMaxObjects - 1,
  // poses 1, 2, ... of project_objects): each rendered at its own pose with the
  // texture fitted to its own mesh, the nearest object compensated at each pixel,
  // its learnt A kept apart from the others' (SurfaceKeying::object).
  struct FurtherObject {
    geometry::TriangleMesh mesh;
    markers::MarkerLayout layout;
  };
  std::vector<FurtherObject> further;
};

// What the frame path shows, as it took it: the texture, whether it compensates,
// and from which of its frames on (a control page confirms a choice by it).
struct ShownLook {
  compensation::SurfaceTexture texture;
  bool compensating = true;
  std::uint64_t since_frame = 0;      // the stage's frame count (project() calls) when it took effect
  std::uint64_t texture_request = 0;  // how many choose_texture() calls it has taken (0: the configured one)
};

class CompensationStage final : public ProjectionStage {
 public:
  static Result<std::unique_ptr<CompensationStage>> create(const geometry::TriangleMesh& mesh,
                                                           const compensation::PixelMap& map,
                                                           const compensation::ColourMixing& mixing,
                                                           const CompensationStageConfig& config);
  void project(const PoseSample& pose, bool neutral, const hal::BackBuffer& out) override;
  void project_objects(std::span<const PoseSample> poses, bool neutral, const hal::BackBuffer& out) override;
  void observe(const hal::FrameView& rgb) override;
  void presented(MonoNs vblank_ns) override;

  // From any thread (one at a time: a control page, a config reload): the texture
  // shown from the next frame on. Lock-free (a mailbox the frame path polls); the
  // z range is fitted to the object as at creation. Refused, with the last good
  // texture kept on the object, when it names an image slot the library has not
  // filled or the mesh has no texture coordinates to map an image by.
  Status choose_texture(const compensation::SurfaceTexture& texture) noexcept;
  // From any thread: compensate (the default), or project the texture as it is
  // (the target through the pixel map: the markers show, the paper's "without
  // compensation"), from the next frame on. Lock-free. What was learnt of the
  // surface stays; with surface memory it goes on learning from the frames shown.
  void set_compensating(bool on) noexcept { compensating_request_.store(on, std::memory_order_relaxed); }
  // From any thread: what the frame path shows now; false before its first frame.
  bool shown(ShownLook& out) const noexcept { return shown_look_.read(out); }
  // Whether `texture` can be shown on this stage's mesh with its library (what
  // create() and choose_texture() check).
  [[nodiscard]] Status can_show(const compensation::SurfaceTexture& texture) const noexcept;
  // The texture the frame path renders now (read from the frame path's thread, or
  // after the loop stopped).
  [[nodiscard]] const compensation::SurfaceTexture& texture() const noexcept { return config_.texture; }

  // Mean |capture - target| (0-255, mean of R, G, B) over the object in the last
  // observed capture; < 0 before the first.
  [[nodiscard]] double last_error() const noexcept { return last_error_.load(std::memory_order_relaxed); }
  // Mean of those errors over every observed frame so far; < 0 before the first.
  [[nodiscard]] double mean_error() const noexcept {
    const auto n = error_count_.load(std::memory_order_relaxed);
    return n > 0 ? error_sum_.load(std::memory_order_relaxed) / static_cast<double>(n) : -1.0;
  }
  // Each observed frame's error in order (at most kErrorLog, the first ones),
  // for the report's curve; read after the loop stopped.
  static constexpr std::size_t kErrorLog = 1 << 15;  // 18 min at 30 Hz
  [[nodiscard]] std::span<const float> error_log() const noexcept { return error_log_; }
  [[nodiscard]] const cv::Mat& target() const noexcept { return target_; }
  // The vblank target() was drawn for (0 before the first frame with a pose).
  [[nodiscard]] MonoNs target_display_ns() const noexcept { return target_display_ns_; }
  [[nodiscard]] const cv::Mat& capture() const noexcept { return capture_; }
  // RGB frames that could not be read (size or format unlike the camera's mode).
  [[nodiscard]] std::uint64_t rejected_frames() const noexcept { return rejected_frames_.load(); }
  // Surface memory: RGB frames learnt from, and those with no projector frame
  // known for their exposure (older than the history, or drawn for no pose or a
  // held one).
  [[nodiscard]] std::uint64_t paired_frames() const noexcept { return paired_frames_.load(); }
  [[nodiscard]] std::uint64_t unpaired_frames() const noexcept { return unpaired_frames_.load(); }

  // Where a frame's time goes, per projector frame (read after the loop stopped):
  // render = the model at the pose and the target C, d(t), keys, cos (frames with a
  // pose); compensate = the step, plus learning from the RGB frames observed since
  // the last frame; output = the frame into the scan-out buffer (in the projector's
  // format, through its inverse response) and into the pairing history.
  // learn = each observe() with surface memory alone (its share of compensate:
  // rendering the model at the capture's moment and eq. (4) on the surface).
  struct StageTimes {
    DurationHistogram render_ms, compensate_ms, output_ms, learn_ms;
  };
  [[nodiscard]] const StageTimes& times() const noexcept { return times_; }

 private:
  CompensationStage(const geometry::TriangleMesh& mesh, const compensation::PixelMap& map,
                    compensation::Compensator comp, const CompensationStageConfig& config);

  // A projector frame the stage drew: what it showed, for which poses, and when.
  struct Shown {
    cv::Mat rgb;                                // CV_8UC3, the projector frame (linear light)
    std::array<PoseSample, kMaxObjects> poses;  // drawn for them (state lost: not drawn; the frame black)
    std::size_t objects = 1;
    MonoNs expected_ns = 0;  // the vblank it was drawn for
    MonoNs shown_ns = 0;     // the vblank it was shown from (presented()); 0 = not yet
    bool drawn = false;
    LitRows lit;  // where rgb may hold light
  };
  static constexpr std::size_t kShownHistory = 8;  // 133 ms at 60 Hz: more than a camera's latency

  bool learn_from(const hal::FrameView& rgb);
  // The texture as it is in the lit columns of projector_rgb_ (compensation off).
  void write_target_as_is() noexcept;
  void measure_error(const cv::Mat& target, const cv::Mat& distance, const cv::Rect& cover);
  // The renderer's planes of `view` for the target, with where its surface lies.
  [[nodiscard]] compensation::ModelView model_view(const render::SurfaceBuffer& view) const noexcept;
  // Every shown object rendered at its pose (model -> RGB camera) and merged by
  // depth: the first into `view` and the target planes, each further one rendered
  // alone and taken where it is nearer (its cos and printed prior into `view`'s
  // planes). `cover` becomes the rectangle holding them all, as does *written.
  bool render_objects(std::span<const geometry::RigidTransform> model_to_rgb, std::span<const char> shown,
                      render::SurfaceBuffer& view, cv::Mat& target, cv::Mat& distance, cv::Mat& keys, cv::Rect* written,
                      cv::Rect& cover);
  // A further object: its model, texture coordinates, keys and the texture fitted
  // to it, and the planes it is rendered into before the merge.
  struct Further {
    Further(const CompensationStageConfig::FurtherObject& object, markers::Appearance appearance,
            const CompensationStageConfig& config, const compensation::SurfaceKeying& keying, std::uint32_t index,
            int width, int height);
    render::SceneObject model;
    compensation::TriangleUvs uvs;
    compensation::TargetSources sources;
    compensation::SurfaceKeying keying;
    float z_min = 0, z_max = 0;
    compensation::SurfaceTexture texture;
    render::SurfaceBuffer view;
    cv::Mat target, distance, keys;
    cv::Rect written;
  };
  void fit_further_textures();

  CompensationStageConfig config_;
  float mesh_z_min_ = 0, mesh_z_max_ = 0;
  Mailbox<compensation::SurfaceTexture> texture_requests_;
  std::uint64_t texture_version_ = 0;  // the last request taken
  std::atomic<bool> compensating_request_{true};
  bool compensating_ = true;  // the frame path's
  std::uint64_t frames_ = 0;  // project() calls
  Mailbox<ShownLook> shown_look_;
  std::array<std::array<std::uint8_t, 256>, 3> linearise_{};  // config_.linearise, or the identity
  render::SceneObject model_;                                 // the mesh and, if given, the printed layout (for A(0))
  render::SurfaceRenderer renderer_;
  render::SurfaceBuffer view_;
  compensation::TriangleUvs uvs_;        // the mesh's corner UVs per triangle (image textures)
  compensation::TargetSources sources_;  // the library, uvs_ and the rig frame for the viewer
  const compensation::PixelMap& map_;
  compensation::Compensator comp_;
  std::unique_ptr<compensation::ReflectanceAtlas> atlas_;  // ReflectanceMemory::model_atlas only
  compensation::SurfaceKeying keying_;
  cv::Mat target_, distance_, keys_, projector_rgb_, capture_;
  cv::Rect target_written_, past_written_;      // where target_ (past_target_) may hold surface
  std::vector<compensation::ColumnSpan> rows_;  // per projector row, for the step
  // Per projector row, where projector_rgb_ holds light (the step's lit columns, or
  // nothing after a neutral frame), and where each scan-out buffer may (by index;
  // drivers flip between two or three).
  std::vector<compensation::ColumnSpan> frame_lit_;
  std::array<LitRows, 4> buffer_lit_;
  StageTimes times_;
  MonoNs pending_learn_ns_ = 0;
  // Surface memory: the frames shown lately (a ring, newest at shown_next_ - 1),
  // and the model rendered at a capture's moment.
  std::unique_ptr<compensation::ReflectanceAtlas> surface_;
  std::array<Shown, kShownHistory> shown_;
  std::size_t shown_next_ = 0;
  render::SurfaceBuffer past_view_;
  cv::Mat past_target_, past_distance_, past_keys_;
  std::vector<compensation::ColumnSpan> past_rows_;
  std::atomic<std::uint64_t> paired_frames_{0}, unpaired_frames_{0};
  bool have_capture_ = false;
  std::atomic<std::uint64_t> rejected_frames_{0};
  bool target_valid_ = false;
  MonoNs target_display_ns_ = 0;
  std::atomic<double> last_error_{-1.0};
  std::atomic<double> error_sum_{0.0};
  std::atomic<std::uint64_t> error_count_{0};
  std::vector<float> error_log_;  // capacity kErrorLog reserved at creation
  std::vector<std::unique_ptr<Further>> further_;
};

}  // namespace fabmark::pipeline
