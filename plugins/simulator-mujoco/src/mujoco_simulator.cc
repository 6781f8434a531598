// simulator-mujoco: the Simulator kind on MuJoCo 2.2.2, the physics MetaWorld runs on.
//
// Build turns the Scene into MJCF (mjcf_builder.h) and compiles it from memory; Reset settles
// the floating hand the way MetaWorld does; Step drives the mocap weld and the finger servos;
// Render draws through OffscreenRenderer, created on the first Render only.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "demogen/mujoco/mjcf_builder.h"
#include "demogen/mujoco/offscreen_renderer.h"
#include "demogen/mujoco/state.h"
#include "demogen/plugin.h"
#include "demogen/simulator.h"

namespace demogen::mujoco {
namespace {


/// Settings of the MuJoCo backend; the physics itself comes from the Scene.
struct MujocoSimulatorConfig {
  int solver_iterations = 50;
  double solver_tolerance = 1e-10;
  int settle_steps = 50;
  std::string render_backend = "auto";
  int egl_device = -1;
  int offscreen_width = 512;
  int offscreen_height = 512;
  int hq_samples = 4;
  int hq_shadow_size = 4096;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(solver_iterations),
             "Newton solver iterations per physics step (MetaWorld: 50)", Range{1, 1000});
    a->Visit(DEMOGEN_NVP(solver_tolerance), "solver tolerance (MetaWorld: 1e-10)", Range{0, 1});
    a->Visit(
        DEMOGEN_NVP(settle_steps),
        "control periods Reset holds the hand at the start with the gripper open (MetaWorld: 50)",
        Range{0, 10000});
    a->Visit(DEMOGEN_NVP(render_backend),
             "headless OpenGL: auto tries an EGL GPU device, then OSMesa (CPU)",
             Choices{{"auto", "osmesa", "egl"}});
    a->Visit(DEMOGEN_NVP(egl_device), "EGL device index; -1: MUJOCO_EGL_DEVICE_ID or the first GPU",
             Range{-1, 64});
    a->Visit(DEMOGEN_NVP(offscreen_width),
             "offscreen buffer width in pixels (largest camera width)", Range{1, 8192});
    a->Visit(DEMOGEN_NVP(offscreen_height),
             "offscreen buffer height in pixels (largest camera height)", Range{1, 8192});
    a->Visit(DEMOGEN_NVP(hq_samples), "multisampling of high-quality frames", Range{0, 16});
    a->Visit(DEMOGEN_NVP(hq_shadow_size),
             "side in texels of the shadow map of high-quality frames (MetaWorld's 4096; on a CPU renderer most of "
             "their cost: 512 is plenty for frames of 128 px)",
             Range{64, 16384});
  }
};

std::string VecText(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", v[0], v[1], v[2]);
  return buf;
}

// MuJoCo reports warnings through one process-wide hook, by default into MUJOCO_LOG.TXT in
// the working directory; they go to the logger of the simulator whose call raised them.
thread_local Logger* current_logger = nullptr;

void RouteWarning(const char* message) {
  if (current_logger != nullptr) current_logger->Warn(std::string("MuJoCo: ") + message);
  else std::fprintf(stderr, "MuJoCo warning: %s\n", message);
}

// Makes `logger` the warning target for the duration of one call.
class WarningScope {
 public:
  explicit WarningScope(Logger& logger) : previous_(current_logger) {
    static std::once_flag installed;
    std::call_once(installed, [] { mju_user_warning = RouteWarning; });
    current_logger = &logger;
  }
  ~WarningScope() { current_logger = previous_; }
  WarningScope(const WarningScope&) = delete;
  WarningScope& operator=(const WarningScope&) = delete;

 private:
  Logger* previous_;
};

// The Simulator on MuJoCo. A failed Build leaves it unbuilt; a state that MuJoCo had to reset
// (diverged physics, full constraint buffers) makes Step fail until the next Reset. Neither
// copyable nor movable.
class MujocoSimulator final : public Simulator {
 public:
  MujocoSimulator(HostContext& host, MujocoSimulatorConfig config)
      : host_(host), config_(std::move(config)) {}

  ~MujocoSimulator() override {
    // the renderer's GPU copies refer to the model: they go first
    renderer_.reset();
  }

  Status Build(const Scene& scene) override {
    WarningScope warnings(host_.logger());
    Clear();
    MjcfOptions options;
    options.solver_iterations = config_.solver_iterations;
    options.solver_tolerance = config_.solver_tolerance;
    options.offscreen_width = config_.offscreen_width;
    options.offscreen_height = config_.offscreen_height;
    auto model = CompileScene(scene, options);
    if (!model.ok()) return model.status().WithPrefix("scene '" + scene.name + "'");
    ModelPtr m = std::move(*model);
    DataPtr d(mj_makeData(m.get()));
    if (!d) return InternalError("mj_makeData failed for scene '" + scene.name + "'");

    // ids of the robot parts
    auto id = [&](mjtObj type, const char* name) { return mj_name2id(m.get(), type, name); };
    hand_ = id(mjOBJ_BODY, GripperNames::kHand);
    const int mocap_body = id(mjOBJ_BODY, GripperNames::kMocap);
    mocap_ = mocap_body >= 0 ? m->body_mocapid[mocap_body] : -1;
    const int hand_joint = id(mjOBJ_JOINT, GripperNames::kHandJoint);
    right_tip_ = id(mjOBJ_SITE, GripperNames::kRightTip);
    left_tip_ = id(mjOBJ_SITE, GripperNames::kLeftTip);
    right_act_ = id(mjOBJ_ACTUATOR, GripperNames::kRightJoint);
    left_act_ = id(mjOBJ_ACTUATOR, GripperNames::kLeftJoint);
    if (hand_ < 0 || hand_joint < 0 || mocap_ < 0 || right_tip_ < 0 || left_tip_ < 0 ||
        right_act_ < 0 || left_act_ < 0) {
      return InternalError("the generated gripper is incomplete in scene '" + scene.name + "'");
    }
    hand_qpos_ = m->jnt_qposadr[hand_joint];

    // ids of the scene's bodies, joints and sites, in Scene order
    for (const Body& b : scene.bodies) {
      const int body = id(mjOBJ_BODY, b.name.c_str());
      body_ids_.push_back(body);
      body_by_name_[b.name] = body;
      for (const Joint& j : b.joints) {
        const int joint = id(mjOBJ_JOINT, j.name.c_str());
        JointSlot slot{m->jnt_qposadr[joint], j.type == JointType::kFree ? 7 : 1, j.initial};
        joint_by_name_[j.name] = joints_.size();
        joints_.push_back(slot);
        if (j.type == JointType::kFree) free_joint_of_body_[body] = slot.qpos_adr;
      }
    }
    for (const Site& s : scene.sites) {
      const int site = id(mjOBJ_SITE, s.name.c_str());
      site_ids_.push_back(site);
      site_by_name_[s.name] = site;
    }
    body_pos0_.assign(m->body_pos, m->body_pos + 3 * m->nbody);
    site_pos0_.assign(m->site_pos, m->site_pos + 3 * m->nsite);
    substeps_ = scene.physics.substeps;
    model_ = std::move(m);
    data_ = std::move(d);
    host_.logger().Debug("built scene '" + scene.name + "': " + std::to_string(model_->nbody) +
                         " bodies, " + std::to_string(model_->nq) + " qpos, " +
                         std::to_string(model_->ngeom) + " geoms");
    return OkStatus();
  }

  Status Reset(const Layout& layout) override {
    WarningScope warnings(host_.logger());
    if (!model_) return FailedPreconditionError("Reset called before Build");
    if (!IsFinite(layout.mocap))
      return InvalidArgumentError("layout.mocap is not finite: " + VecText(layout.mocap));
    mjModel* m = model_.get();
    mjData* d = data_.get();
    reset_ = false;

    // the built scene's initial state, with model edits of earlier layouts undone
    mj_resetData(m, d);
    std::copy(body_pos0_.begin(), body_pos0_.end(), m->body_pos);
    std::copy(site_pos0_.begin(), site_pos0_.end(), m->site_pos);
    for (const JointSlot& j : joints_) {
      if (j.width == 1) d->qpos[j.qpos_adr] = j.initial;
    }

    // the layout: body positions (a free body moves through its joint), joints, sites
    for (const auto& [name, pos] : layout.body_positions) {
      auto it = body_by_name_.find(name);
      if (it == body_by_name_.end())
        return InvalidArgumentError("layout: the scene has no body '" + name + "'");
      if (!IsFinite(pos))
        return InvalidArgumentError("layout: body '" + name + "' position is not finite");
      auto free = free_joint_of_body_.find(it->second);
      for (int i = 0; i < 3; ++i) {
        if (free != free_joint_of_body_.end()) {
          d->qpos[free->second + i] = pos[i];
        } else {
          m->body_pos[3 * it->second + i] = pos[i];
        }
      }
    }
    for (const auto& [name, value] : layout.joint_positions) {
      auto it = joint_by_name_.find(name);
      if (it == joint_by_name_.end())
        return InvalidArgumentError("layout: the scene has no joint '" + name + "'");
      if (!std::isfinite(value))
        return InvalidArgumentError("layout: joint '" + name + "' value is not finite");
      const JointSlot& j = joints_[it->second];
      if (j.width != 1) {
        return InvalidArgumentError("layout: joint '" + name +
                                    "' is a free joint; place its body with body_positions");
      }
      d->qpos[j.qpos_adr] = value;
    }
    for (const auto& [name, pos] : layout.site_positions) {
      auto it = site_by_name_.find(name);
      if (it == site_by_name_.end())
        return InvalidArgumentError("layout: the scene has no site '" + name + "'");
      if (!IsFinite(pos))
        return InvalidArgumentError("layout: site '" + name + "' position is not finite");
      for (int i = 0; i < 3; ++i) m->site_pos[3 * it->second + i] = pos[i];
      // a site compiled at its body's origin is marked "same frame" and would keep reading
      // the body's position; a moved site has a frame of its own
      m->site_sameframe[it->second] = 0;
    }

    // the hand starts at the target, then settles there with the gripper open (MetaWorld:
    // 50 control periods of mocap <- start, ctrl <- open)
    for (int i = 0; i < 3; ++i) d->qpos[hand_qpos_ + i] = layout.mocap[i];
    d->qpos[hand_qpos_ + 3] = 1;
    for (int i = 4; i < 7; ++i) d->qpos[hand_qpos_ + i] = 0;
    Control open;
    open.mocap = layout.mocap;
    open.grip = -1;
    for (int i = 0; i < config_.settle_steps; ++i) Drive(open);
    mj_kinematics(m, d);
    DEMOGEN_RETURN_IF_ERROR(CheckWarnings("Reset"));
    reset_ = true;
    return OkStatus();
  }

  Status Step(const Control& control) override {
    WarningScope warnings(host_.logger());
    if (!reset_) return FailedPreconditionError("Step called before Reset");
    if (!IsFinite(control.mocap) || !std::isfinite(control.grip)) {
      return InvalidArgumentError("control has a non-finite value: mocap " +
                                  VecText(control.mocap) + ", grip " +
                                  std::to_string(control.grip));
    }
    Drive(control);
    // positions the readout and renderer see are those of the state now, not one substep ago
    mj_kinematics(model_.get(), data_.get());
    return CheckWarnings("Step");
  }

  Expected<Readout> Read() const override {
    if (!reset_) return FailedPreconditionError("Read called before Reset");
    const mjData* d = data_.get();
    Readout r;
    r.time = d->time;
    r.hand = Point(d->xpos, hand_);
    r.right_tip = Point(d->site_xpos, right_tip_);
    r.left_tip = Point(d->site_xpos, left_tip_);
    r.sites.reserve(site_ids_.size());
    for (int s : site_ids_) r.sites.push_back(Point(d->site_xpos, s));
    for (const JointSlot& j : joints_) {
      for (int i = 0; i < j.width; ++i) r.joints.push_back(d->qpos[j.qpos_adr + i]);
    }
    r.bodies.reserve(body_ids_.size());
    for (int b : body_ids_) {
      Pose p;
      p.pos = Point(d->xpos, b);
      for (int i = 0; i < 4; ++i) p.quat[i] = d->xquat[4 * b + i];
      r.bodies.push_back(p);
    }
    return r;
  }

  Expected<Image> Render(const Camera& camera) override {
    if (!reset_) return FailedPreconditionError("Render called before Reset");
    if (!renderer_) {
      if (!render_unavailable_.ok()) return render_unavailable_;
      RendererOptions options;
      options.backend = config_.render_backend;
      options.egl_device = config_.egl_device;
      options.buffer_width = config_.offscreen_width;
      options.buffer_height = config_.offscreen_height;
      options.hq_samples = config_.hq_samples;
      options.hq_shadow_size = config_.hq_shadow_size;
      auto made = OffscreenRenderer::Create(options, host_.logger());
      if (!made.ok()) {
        render_unavailable_ = made.status();
        return render_unavailable_;
      }
      renderer_ = std::move(*made);
    }
    return renderer_->Render(model_.get(), data_.get(), camera);
  }

  Expected<SimState> SaveState() const override {
    if (!reset_) return FailedPreconditionError("SaveState called before Reset");
    return SaveMujocoState(model_.get(), data_.get());
  }

  Status RestoreState(const SimState& state) override {
    if (!model_) return FailedPreconditionError("RestoreState called before Build");
    DEMOGEN_RETURN_IF_ERROR(RestoreMujocoState(state, model_.get(), data_.get()));
    reset_ = true;
    return OkStatus();
  }

 private:
  struct JointSlot {
    int qpos_adr;
    int width;  // 7 for a free joint
    double initial;
  };

  static Vec3 Point(const mjtNum* array, int index) {
    return {array[3 * index], array[3 * index + 1], array[3 * index + 2]};
  }

  // one control period: mocap target, finger servos, substeps
  void Drive(const Control& c) {
    mjData* d = data_.get();
    for (int i = 0; i < 3; ++i) d->mocap_pos[3 * mocap_ + i] = c.mocap[i];
    d->mocap_quat[4 * mocap_] = 1;
    for (int i = 1; i < 4; ++i) d->mocap_quat[4 * mocap_ + i] = 0;
    d->ctrl[right_act_] = c.grip;
    d->ctrl[left_act_] = -c.grip;
    for (int i = 0; i < substeps_; ++i) mj_step(model_.get(), d);
  }

  // MuJoCo resets a diverged state silently and drops constraints past its buffers
  Status CheckWarnings(const char* call) {
    mjData* d = data_.get();
    static constexpr std::pair<int, const char*> kFatal[] = {
        {mjWARN_BADQACC, "bad acceleration"},
        {mjWARN_BADQVEL, "bad velocity"},
        {mjWARN_BADQPOS, "bad position"},
        {mjWARN_CNSTRFULL, "constraint buffer full"},
        {mjWARN_CONTACTFULL, "contact buffer full"}};
    for (const auto& [warning, text] : kFatal) {
      if (d->warning[warning].number > 0) {
        d->warning[warning].number = 0;
        reset_ = false;
        return InternalError(std::string(call) + ": the simulation became invalid (" + text +
                             " at t = " + std::to_string(d->time) + ", MuJoCo index " +
                             std::to_string(d->warning[warning].lastinfo) +
                             "); Reset before stepping again");
      }
    }
    return OkStatus();
  }

  void Clear() {
    if (renderer_) renderer_->ReleaseModel();
    data_.reset();
    model_.reset();
    reset_ = false;
    body_ids_.clear();
    site_ids_.clear();
    joints_.clear();
    body_by_name_.clear();
    joint_by_name_.clear();
    site_by_name_.clear();
    free_joint_of_body_.clear();
  }

  HostContext& host_;
  MujocoSimulatorConfig config_;
  ModelPtr model_;
  DataPtr data_;
  bool reset_ = false;
  int substeps_ = 5;
  int hand_ = -1;
  int hand_qpos_ = -1;
  int mocap_ = -1;
  int right_tip_ = -1;
  int left_tip_ = -1;
  int right_act_ = -1;
  int left_act_ = -1;
  std::vector<int> body_ids_;
  std::vector<int> site_ids_;
  std::vector<JointSlot> joints_;
  std::map<std::string, int> body_by_name_;
  std::map<std::string, size_t> joint_by_name_;
  std::map<std::string, int> site_by_name_;
  std::map<int, int> free_joint_of_body_;  // body id -> qpos address
  std::vector<mjtNum> body_pos0_;
  std::vector<mjtNum> site_pos0_;
  std::unique_ptr<OffscreenRenderer> renderer_;
  Status render_unavailable_;
};

}  // namespace
}  // namespace demogen::mujoco

DEMOGEN_PLUGIN(
    demogen::mujoco::MujocoSimulator, demogen::Simulator, demogen::mujoco::MujocoSimulatorConfig,
    "simulator-mujoco", "1.0.0",
    "MuJoCo 2.2.2 physics with a floating two-finger hand; OSMesa/EGL offscreen rendering",
    DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN_LIBRARY();
