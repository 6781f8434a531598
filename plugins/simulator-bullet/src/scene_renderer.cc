// scene_renderer.cc: Bullet poses drawn by the MuJoCo backend's renderer.
#include "scene_renderer.h"

#include <string>
#include <utility>

#include "demogen/mujoco/mjcf_builder.h"
#include "demogen/mujoco/offscreen_renderer.h"

namespace demogen::bullet {
namespace {

namespace mj = ::demogen::mujoco;

// a kinematic MJCF of the scene: each body is a mocap body whose pose is copied in per frame
class MujocoSceneRenderer final : public SceneRenderer {
 public:
  static Expected<std::unique_ptr<SceneRenderer>> Create(const Scene& scene, Logger& logger) {
    mj::MjcfOptions options;
    options.kinematic = true;
    DEMOGEN_ASSIGN_OR_RETURN(mj::ModelPtr model, mj::CompileScene(scene, options));
    mj::DataPtr data(mj_makeData(model.get()));
    if (!data) return InternalError("mj_makeData failed for the kinematic copy of '" + scene.name + "'");
    std::unique_ptr<MujocoSceneRenderer> out(new MujocoSceneRenderer(std::move(model), std::move(data)));
    // look every body and site up once
    const mjModel* m = out->model_.get();
    for (const auto& b : scene.bodies) {
      int id = mj_name2id(m, mjOBJ_BODY, b.name.c_str());
      if (id < 0) return InternalError("kinematic scene lacks body '" + b.name + "'");
      out->body_ids_.push_back(id);
    }
    for (const auto& s : scene.sites) {
      int id = mj_name2id(m, mjOBJ_SITE, s.name.c_str());
      if (id < 0) return InternalError("kinematic scene lacks site '" + s.name + "'");
      out->site_ids_.push_back(id);
    }
    out->hand_id_ = mj_name2id(m, mjOBJ_BODY, mj::GripperNames::kHand);
    out->finger_ids_[0] = mj_name2id(m, mjOBJ_BODY, mj::GripperNames::kRightFinger);
    out->finger_ids_[1] = mj_name2id(m, mjOBJ_BODY, mj::GripperNames::kLeftFinger);
    if (out->hand_id_ < 0 || out->finger_ids_[0] < 0 || out->finger_ids_[1] < 0) {
      return InternalError("kinematic scene lacks the gripper bodies");
    }
    DEMOGEN_ASSIGN_OR_RETURN(out->renderer_, mj::OffscreenRenderer::Create({}, logger));
    return std::unique_ptr<SceneRenderer>(std::move(out));
  }

  Expected<Image> Render(const ScenePoses& poses, const Camera& camera) override {
    mjModel* m = model_.get();
    mjData* d = data_.get();
    if (poses.bodies.size() != body_ids_.size() || poses.sites.size() != site_ids_.size()) {
      return InvalidArgumentError("poses do not match the scene the renderer was made for");
    }
    for (size_t i = 0; i < body_ids_.size(); ++i) {
      DEMOGEN_RETURN_IF_ERROR(mj::SetKinematicPose(m, d, body_ids_[i], poses.bodies[i]));
    }
    DEMOGEN_RETURN_IF_ERROR(mj::SetKinematicPose(m, d, hand_id_, poses.hand));
    DEMOGEN_RETURN_IF_ERROR(mj::SetKinematicPose(m, d, finger_ids_[0], poses.right_finger));
    DEMOGEN_RETURN_IF_ERROR(mj::SetKinematicPose(m, d, finger_ids_[1], poses.left_finger));
    // sites: a layout may have moved them within their bodies; place them from the world
    // positions, expressed in their body's frame
    mj_kinematics(m, d);
    for (size_t i = 0; i < site_ids_.size(); ++i) {
      int id = site_ids_[i];
      int body = m->site_bodyid[id];
      mjtNum world[3] = {poses.sites[i][0], poses.sites[i][1], poses.sites[i][2]};
      mjtNum rel[3] = {world[0] - d->xpos[3 * body], world[1] - d->xpos[3 * body + 1],
                       world[2] - d->xpos[3 * body + 2]};
      mjtNum local[3];
      mju_rotVecMatT(local, rel, d->xmat + 9 * body);
      for (int k = 0; k < 3; ++k) m->site_pos[3 * id + k] = local[k];
    }
    mj_kinematics(m, d);
    return renderer_->Render(m, d, camera);
  }

  ~MujocoSceneRenderer() override {
    if (renderer_) renderer_->ReleaseModel();
  }

 private:
  MujocoSceneRenderer(mj::ModelPtr model, mj::DataPtr data) : model_(std::move(model)), data_(std::move(data)) {}

  mj::ModelPtr model_;
  mj::DataPtr data_;
  std::unique_ptr<mj::OffscreenRenderer> renderer_;
  std::vector<int> body_ids_;
  std::vector<int> site_ids_;
  int hand_id_ = -1;
  int finger_ids_[2] = {-1, -1};
};

}  // namespace

Expected<std::unique_ptr<SceneRenderer>> MakeSceneRenderer(const Scene& scene, Logger& logger) {
  return MujocoSceneRenderer::Create(scene, logger);
}

}  // namespace demogen::bullet
