// SPDX-License-Identifier: MIT
#include "app/eval/faithful_validity.hpp"

#include <memory>
#include <mutex>
#include <opencv2/core.hpp>

#include "app/sim/virtual_rig.hpp"

namespace fabmark::eval {
namespace {

struct ThreadState {
  ThreadState(const rig::VirtualWorld& rig, const geometry::TriangleMesh& mesh, const markers::MarkerLayout& layout,
              const FaithfulConfig& config, std::span<const markers::MarkerLayout> others)
      : world(rig, render::SceneObject(mesh, layout, config.appearance)), own(rig.ir, layout, config.registration) {
    for (const auto& o : others)
      rivals.push_back(std::make_unique<registration::Registration>(rig.ir, o, config.registration));
  }
  sim::VirtualRig world;
  registration::Registration own;
  std::vector<std::unique_ptr<registration::Registration>> rivals;
  sim::GroundTruth truth;
  cv::Mat left, right;
};

}  // namespace

std::vector<FaithfulResult> judge_faithfully(const rig::VirtualWorld& rig, const geometry::TriangleMesh& mesh,
                                             const markers::MarkerLayout& layout,
                                             std::span<const placement::Viewpoint> views, const FaithfulConfig& config,
                                             placement::WorkerPool& pool, std::span<const markers::MarkerLayout> others,
                                             const FaithfulProgress& progress) {
  std::vector<FaithfulResult> results(views.size());
  std::vector<std::unique_ptr<ThreadState>> states(static_cast<std::size_t>(pool.threads()));
  const Eigen::Vector3d centre = mesh.bounds().centre().cast<double>();
  std::mutex progress_mutex;
  std::size_t done = 0;
  pool.run(views.size(), [&](std::size_t v, int thread) {
    auto& state = states[static_cast<std::size_t>(thread)];
    if (!state) state = std::make_unique<ThreadState>(rig, mesh, layout, config, others);
    state->world.set_pose(views[v].model_to_left);
    state->world.render_ir_pair(true, config.seed + v, state->left, state->right);
    state->world.truth(state->truth);
    FaithfulResult& r = results[v];
    for (const auto& m : state->truth.markers) r.visible_both += m.left_visible && m.right_visible ? 1 : 0;
    const registration::PoseEstimate& e = state->own.estimate(state->left, state->right);
    r.status = e.status;
    if (e.status == registration::PoseStatus::ok) {
      const geometry::RigidTransform& truth = views[v].model_to_left;
      r.rotation_error_rad = e.pose.rotation_angle_to(truth);
      r.translation_error_mm = (e.pose.apply(centre) - truth.apply(centre)).norm();
      r.valid = r.rotation_error_rad <= config.max_rotation_rad && r.translation_error_mm <= config.max_translation_mm;
    }
    for (const auto& rival : state->rivals)
      if (rival->estimate(state->left, state->right).status == registration::PoseStatus::ok) r.confused = true;
    if (r.confused) r.valid = false;
    if (progress) {
      const std::lock_guard lock(progress_mutex);
      progress(++done, views.size());
    }
  });
  return results;
}

}  // namespace fabmark::eval
