// generator-render: the physics-grounded VideoGenerator (the paper's DVG replaced by the
// simulator itself).
//
// Generate resets the request's simulator to the request's layout, executes the motion plan
// with a tracking controller (the contract is in demogen/plan.h), renders the camera's
// frames and draws the pose video. Frames are the only output a learner may use: actions
// reach the metadata only under the oracle-ablation flag record_oracle_actions. The plugin
// sees the request alone, never a task's success predicate or expert.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "demogen/camera_model.h"
#include "demogen/kinematics.h"
#include "demogen/plan.h"
#include "demogen/plugin.h"
#include "demogen/video_generator.h"
#include "pose_drawing.h"
#include "render_config.h"

namespace demogen::generator_render {
namespace {

constexpr const char* kPluginName = "generator-render";
constexpr const char* kPluginVersion = "0.1.0";

// what a plan step's target is relative to
struct EntityRef {
  enum class Kind { kAbsolute, kSite, kBody };
  Kind kind = Kind::kAbsolute;
  size_t index = 0;
};

double Distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

std::string StepName(size_t i, const PlanStep& step) {
  return "plan step " + std::to_string(i) + " (\"" + step.primitive + "\")";
}

// the sites and bodies of a scene, for error messages
std::string EntityList(const Scene& scene) {
  std::string sites, bodies;
  for (const Site& s : scene.sites) sites += (sites.empty() ? "" : ", ") + s.name;
  for (const Body& b : scene.bodies) bodies += (bodies.empty() ? "" : ", ") + b.name;
  return "sites: " + (sites.empty() ? std::string("none") : sites) +
         "; bodies: " + (bodies.empty() ? std::string("none") : bodies);
}

// checks every step of the plan and resolves its entity (a site first, else a body)
Expected<std::vector<EntityRef>> CheckPlan(const MotionPlan& plan, const Scene& scene) {
  if (plan.steps.empty()) {
    return InvalidArgumentError("the plan for '" + plan.task + "' has no steps; a demonstration needs at least one");
  }
  std::vector<EntityRef> refs;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const PlanStep& step = plan.steps[i];
    const std::string where = StepName(i, step);
    if (FindPlanPrimitive(step.primitive) == nullptr) {
      return InvalidArgumentError(where + ": unknown primitive \"" + step.primitive +
                                  "\"; the allowed primitives are " + PlanPrimitiveNames());
    }
    if (!IsFinite(step.offset)) {
      return InvalidArgumentError(where + ": offset holds a non-finite value; every plan number must be finite");
    }
    if (!std::isfinite(step.gripper) || !std::isfinite(step.gain) || !std::isfinite(step.tolerance)) {
      return InvalidArgumentError(where + ": gripper, gain and tolerance must be finite (got " +
                                  std::to_string(step.gripper) + ", " + std::to_string(step.gain) + ", " +
                                  std::to_string(step.tolerance) + ")");
    }
    if (step.gain <= 0 || step.tolerance < 0) {
      return InvalidArgumentError(where + ": gain must be > 0 and tolerance >= 0 (got gain " +
                                  std::to_string(step.gain) + ", tolerance " + std::to_string(step.tolerance) + ")");
    }
    if (step.max_steps < 1) {
      return InvalidArgumentError(where + ": max_steps must be at least 1, got " + std::to_string(step.max_steps));
    }
    // the entity: "" is absolute, else a site, else a body of the scene
    EntityRef ref;
    if (!step.entity.empty()) {
      auto site = std::find_if(scene.sites.begin(), scene.sites.end(),
                               [&](const Site& s) { return s.name == step.entity; });
      auto body = std::find_if(scene.bodies.begin(), scene.bodies.end(),
                               [&](const Body& b) { return b.name == step.entity; });
      if (site != scene.sites.end()) {
        ref = {EntityRef::Kind::kSite, static_cast<size_t>(site - scene.sites.begin())};
      } else if (body != scene.bodies.end()) {
        ref = {EntityRef::Kind::kBody, static_cast<size_t>(body - scene.bodies.begin())};
      } else {
        return InvalidArgumentError(where + ": entity \"" + step.entity + "\" names nothing in scene '" +
                                    scene.name + "' (" + EntityList(scene) + "; \"\" = absolute)");
      }
    }
    refs.push_back(ref);
  }
  return refs;
}

// the request's other fields
Status CheckRequest(const GenerateRequest& request) {
  if (request.simulator == nullptr) {
    return InvalidArgumentError(
        "request.simulator is null; generator-render executes the plan in a simulator: Build one with "
        "request.scene and pass it in the request");
  }
  if (request.max_frames < 1 || request.frame_skip < 1) {
    return InvalidArgumentError("max_frames and frame_skip must be at least 1 (got " +
                                std::to_string(request.max_frames) + " and " + std::to_string(request.frame_skip) +
                                "; the paper samples 36 frames every 3 control steps)");
  }
  if (request.camera.width < 1 || request.camera.height < 1) {
    return InvalidArgumentError("the camera size " + std::to_string(request.camera.width) + "x" +
                                std::to_string(request.camera.height) + " is empty");
  }
  const Physics& physics = request.scene.physics;
  if (!(physics.timestep > 0) || physics.substeps < 1) {
    return InvalidArgumentError("scene '" + request.scene.name + "' has no positive control period (timestep " +
                                std::to_string(physics.timestep) + ", substeps " +
                                std::to_string(physics.substeps) + ")");
  }
  if (!IsFinite(request.layout.mocap)) {
    return InvalidArgumentError("layout.mocap holds a non-finite value");
  }
  return OkStatus();
}

// the world point a step aims at, from the latest readout
Vec3 TargetOf(const EntityRef& ref, const PlanStep& step, const Readout& readout) {
  Vec3 base{0, 0, 0};
  if (ref.kind == EntityRef::Kind::kSite) base = readout.sites[ref.index];
  if (ref.kind == EntityRef::Kind::kBody) base = readout.bodies[ref.index].pos;
  return {base[0] + step.offset[0], base[1] + step.offset[1], base[2] + step.offset[2]};
}

/// Executes plans in the request's simulator and renders them. Not copyable or movable; one
/// instance serves one thread at a time (the simulator it drives is single-threaded).
class RenderGenerator final : public VideoGenerator {
 public:
  RenderGenerator(HostContext& host, RenderGeneratorConfig config) : host_(host), config_(std::move(config)) {
    if (config_.record_oracle_actions) {
      host_.logger().Warn(
          "record_oracle_actions is on: the executed actions and the true hand go into the metadata, for an "
          "oracle ablation or for measuring labels (`demogen label` gives them to ORACLE labelers only)");
    }
  }

  Expected<GeneratedDemo> Generate(const GenerateRequest& request) override {
    DEMOGEN_RETURN_IF_ERROR(CheckRequest(request));
    DEMOGEN_ASSIGN_OR_RETURN(std::vector<EntityRef> refs, CheckPlan(request.plan, request.scene));
    Simulator& sim = *request.simulator;
    const Scene& scene = request.scene;
    const Gripper& gripper = scene.gripper;

    // start from the layout; the simulator must have been built with this scene
    Status reset = sim.Reset(request.layout);
    if (!reset.ok()) return reset.WithPrefix("resetting the simulator to the request's layout");
    DEMOGEN_ASSIGN_OR_RETURN(Readout readout, sim.Read());
    if (readout.sites.size() != scene.sites.size() || readout.bodies.size() != scene.bodies.size()) {
      return FailedPreconditionError(
          "the simulator reports " + std::to_string(readout.sites.size()) + " sites and " +
          std::to_string(readout.bodies.size()) + " bodies but scene '" + scene.name + "' has " +
          std::to_string(scene.sites.size()) + " and " + std::to_string(scene.bodies.size()) +
          "; Build the simulator with request.scene before Generate");
    }
    Vec3 mocap = request.layout.mocap;

    // the frames: every control step when full_rate, else only the sampled clip
    const CameraModel camera(request.camera);
    const PoseStyle style{config_.pose_hand_radius, config_.pose_finger_radius};
    const double control_hz = 1.0 / (scene.physics.timestep * scene.physics.substeps);
    GeneratedDemo demo;
    demo.video.fps = config_.full_rate ? control_hz : control_hz / request.frame_skip;
    demo.video.camera = request.camera;
    if (config_.pose_video) demo.pose_video.fps = demo.video.fps;
    std::vector<int> sampled_frames, sampled_steps;
    std::vector<std::array<double, 4>> oracle_hand;  // per frame: hand x, y, z, openness
    auto capture = [&](int control_step, const Readout& r) -> Status {
      const bool sampled = control_step % request.frame_skip == 0 &&
                           static_cast<int>(sampled_frames.size()) < request.max_frames;
      if (!config_.full_rate && !sampled) return OkStatus();
      auto frame = sim.Render(request.camera);
      if (!frame.ok()) return frame.status().WithPrefix("rendering control step " + std::to_string(control_step));
      demo.video.frames.push_back(std::move(*frame));
      if (config_.record_oracle_actions) {
        oracle_hand.push_back({r.hand[0], r.hand[1], r.hand[2], GripperOpenness(r.right_tip, r.left_tip)});
      }
      if (config_.pose_video) {
        demo.pose_video.frames.push_back(DrawGripperPose(camera, r.hand, r.right_tip, r.left_tip, style));
      }
      if (sampled) {
        sampled_frames.push_back(static_cast<int>(demo.video.frames.size()) - 1);
        sampled_steps.push_back(control_step);
      }
      return OkStatus();
    };
    DEMOGEN_RETURN_IF_ERROR(capture(0, readout));

    // the plan, step by step, under the total budget
    nlohmann::ordered_json steps_json = nlohmann::ordered_json::array();
    std::vector<std::array<double, 4>> actions;
    int executed = 0, noisy = 0, stalled = 0;
    bool budget_exhausted = false;
    // the noise's stream, independent of the layout's (as the experts' noise in demogen collect)
    std::mt19937_64 noise_rng(request.seed ^ 0x9e3779b97f4a7c15ULL);
    std::uniform_real_distribution<double> unit(0.0, 1.0), draw(-1.0, 1.0);
    for (size_t i = 0; i < request.plan.steps.size(); ++i) {
      const PlanStep& step = request.plan.steps[i];
      const PlanPrimitive& primitive = *FindPlanPrimitive(step.primitive);
      const bool hold = primitive.motion == PlanMotion::kHold;
      const double grip = std::clamp(step.gripper, -1.0, 1.0);
      std::string status = "not_run";
      int taken = 0;
      double distance = Distance(TargetOf(refs[i], step, readout), readout.hand);
      std::vector<Vec3> hands{readout.hand};  // this step's hand, one per control step taken
      if (!budget_exhausted) {
        for (;;) {
          distance = Distance(TargetOf(refs[i], step, readout), readout.hand);
          if (!hold && distance < step.tolerance) {
            status = "completed";
            break;
          }
          if (!hold && config_.stall_steps > 0 && taken >= config_.stall_steps &&
              Distance(hands[taken - config_.stall_steps], readout.hand) < config_.stall_cm / 100.0) {
            status = "stalled";
            ++stalled;
            break;
          }
          if (taken >= step.max_steps) {
            status = hold ? "completed" : "timed_out";
            break;
          }
          if (executed >= config_.step_budget) {
            status = "cut";
            budget_exhausted = true;
            break;
          }
          // the tracking action, applied to the mocap as MetaWorld scales it
          const Vec3 target = TargetOf(refs[i], step, readout);
          std::array<double, 4> action{0, 0, 0, grip};
          for (int k = 0; k < 3 && !hold; ++k) {
            action[k] = std::clamp(step.gain * (target[k] - readout.hand[k]), -1.0, 1.0);
          }
          if (config_.epsilon > 0 && unit(noise_rng) < config_.epsilon) {
            for (double& a : action) a = draw(noise_rng);
            ++noisy;
          }
          mocap = AdvanceMocap(mocap, {action[0], action[1], action[2]}, gripper);
          Status stepped = sim.Step(Control{mocap, action[3]});
          if (!stepped.ok()) return stepped.WithPrefix(StepName(i, step) + ", control step " + std::to_string(executed + 1));
          ++executed;
          ++taken;
          DEMOGEN_ASSIGN_OR_RETURN(readout, sim.Read());
          hands.push_back(readout.hand);
          if (config_.record_oracle_actions) actions.push_back(action);
          DEMOGEN_RETURN_IF_ERROR(capture(executed, readout));
        }
      }
      nlohmann::ordered_json record = {{"index", i},
                                       {"primitive", step.primitive},
                                       {"entity", step.entity},
                                       {"status", status},
                                       {"control_steps", taken}};
      if (!hold && status != "not_run") record["final_distance"] = distance;
      steps_json.push_back(std::move(record));
    }

    // the metadata: what ran and which frames form the sampled clip
    nlohmann::ordered_json meta = {{"plugin", kPluginName},
                                   {"version", kPluginVersion},
                                   {"task", request.plan.task},
                                   {"scene", scene.name},
                                   {"seed", request.seed},
                                   {"executed_steps", executed},
                                   {"step_budget", config_.step_budget},
                                   {"budget_exhausted", budget_exhausted},
                                   {"epsilon", config_.epsilon},
                                   {"noisy_steps", noisy},
                                   {"stall_steps", config_.stall_steps},
                                   {"stall_cm", config_.stall_cm},
                                   {"stalled_plan_steps", stalled},
                                   {"plan_steps", steps_json},
                                   {"control_rate_hz", control_hz},
                                   {"full_rate", config_.full_rate},
                                   {"frame_skip", request.frame_skip},
                                   {"max_frames", request.max_frames},
                                   {"sampled_frames", sampled_frames},
                                   {"sampled_control_steps", sampled_steps},
                                   {"sampled_fps", control_hz / request.frame_skip}};
    if (config_.record_oracle_actions) {
      meta["oracle_actions"] = actions;
      meta["oracle_hand"] = oracle_hand;
    }
    demo.metadata_json = meta.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    host_.logger().Debug("executed " + std::to_string(executed) + " control steps, " +
                         std::to_string(demo.video.frames.size()) + " frames");
    return demo;
  }

 private:
  HostContext& host_;
  RenderGeneratorConfig config_;
};

}  // namespace
}  // namespace demogen::generator_render

DEMOGEN_PLUGIN(demogen::generator_render::RenderGenerator, demogen::VideoGenerator,
               demogen::generator_render::RenderGeneratorConfig, "generator-render", "0.1.0",
               "Executes the motion plan in the simulator with a tracking controller and renders the demo and pose video",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN_LIBRARY();
