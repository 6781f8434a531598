// TaskEnv: reset, step, observation, success and reward of a task on any Simulator.
#include "demogen/core/tasks/task_env.h"

#include <algorithm>
#include <cmath>

#include "demogen/kinematics.h"

namespace demogen::core::tasks {

namespace {

// the task state of a readout, the observation site given by its index in Readout::sites
TaskState StateOf(const Readout& readout, size_t obs_site, const Vec3& goal) {
  TaskState state;
  state.hand = readout.hand;
  state.obj = readout.sites[obs_site];
  for (size_t i = 0; i < 3; ++i) state.tcp[i] = 0.5 * (readout.right_tip[i] + readout.left_tip[i]);
  state.goal = goal;
  return state;
}

}  // namespace

Expected<TaskState> TaskStateOf(const TaskDefinition& task, const Readout& readout, const Vec3& goal) {
  const Scene& scene = task.scene;
  if (readout.sites.size() != scene.sites.size() || readout.bodies.size() != scene.bodies.size()) {
    return InternalError("simulator readout has " + std::to_string(readout.sites.size()) + " sites and " +
                         std::to_string(readout.bodies.size()) + " bodies; the scene of '" + task.info.name +
                         "' has " + std::to_string(scene.sites.size()) + " and " +
                         std::to_string(scene.bodies.size()));
  }
  for (size_t i = 0; i < scene.sites.size(); ++i) {
    if (scene.sites[i].name == task.observation.site) return StateOf(readout, i, goal);
  }
  return InvalidArgumentError(task.source_file + ": observation.site '" + task.observation.site +
                              "' is not a site of the scene");
}

TaskEnv::TaskEnv(Simulator& sim, const TaskDefinition& task, Scene scene)
    : sim_(&sim), task_(&task), scene_(std::move(scene)) {}

Expected<TaskEnv> TaskEnv::Create(Simulator& sim, const TaskDefinition& task) {
  TaskEnv env(sim, task, task.BuildScene());
  // resolve the observation site and quaternion body to readout indices
  for (size_t i = 0; i < env.scene_.sites.size(); ++i) {
    if (env.scene_.sites[i].name == task.observation.site) env.obs_site_ = static_cast<int>(i);
  }
  if (env.obs_site_ < 0) {
    return InvalidArgumentError(task.source_file + ": observation.site '" + task.observation.site +
                                "' is not a site of the scene");
  }
  if (task.observation.quat_source == ObservationSpec::QuatSource::kBody) {
    for (size_t i = 0; i < env.scene_.bodies.size(); ++i) {
      if (env.scene_.bodies[i].name == task.observation.quat_body) env.quat_body_ = static_cast<int>(i);
    }
    if (env.quat_body_ < 0) {
      return InvalidArgumentError(task.source_file + ": observation.quat.body '" + task.observation.quat_body +
                                  "' is not a body of the scene");
    }
  }
  Status built = sim.Build(env.scene_);
  if (!built.ok()) return built.WithPrefix("task '" + task.info.name + "' (" + task.source_file + ")");
  return env;
}

Expected<std::vector<double>> TaskEnv::Frame(const Readout& readout, TaskState* state) const {
  if (readout.sites.size() != scene_.sites.size() || readout.bodies.size() != scene_.bodies.size()) {
    return InternalError("simulator readout has " + std::to_string(readout.sites.size()) + " sites and " +
                         std::to_string(readout.bodies.size()) + " bodies; the scene of '" + task_->info.name +
                         "' has " + std::to_string(scene_.sites.size()) + " and " +
                         std::to_string(scene_.bodies.size()));
  }
  std::vector<double> f(ObservationLayout::kFrame, 0.0);
  // hand and gripper openness
  for (size_t i = 0; i < 3; ++i) f[ObservationLayout::kHand + i] = readout.hand[i];
  f[ObservationLayout::kGripper] = GripperOpenness(readout.right_tip, readout.left_tip);
  // the task's observation point and quaternion; the second object stays zero
  const Vec3& obj = readout.sites[static_cast<size_t>(obs_site_)];
  for (size_t i = 0; i < 3; ++i) f[ObservationLayout::kObject + i] = obj[i];
  const ObservationSpec& o = task_->observation;
  if (o.quat_source != ObservationSpec::QuatSource::kZeros) {
    Quat q = o.quat_source == ObservationSpec::QuatSource::kConstant
                 ? o.quat_constant
                 : Multiply(readout.bodies[static_cast<size_t>(quat_body_)].quat, o.quat_post);
    Quat out = o.xyzw ? Quat{q[1], q[2], q[3], q[0]} : q;
    for (size_t i = 0; i < 4; ++i) f[ObservationLayout::kQuat + i] = out[i];
  }
  if (state != nullptr) *state = StateOf(readout, static_cast<size_t>(obs_site_), setup_.goal);
  return f;
}

Expected<std::vector<double>> TaskEnv::Reset(uint64_t seed) {
  DEMOGEN_ASSIGN_OR_RETURN(setup_, task_->SampleEpisode(seed));
  Status reset = sim_->Reset(setup_.layout);
  if (!reset.ok()) return reset.WithPrefix("task '" + task_->info.name + "' reset (seed " + std::to_string(seed) + ")");
  DEMOGEN_ASSIGN_OR_RETURN(Readout readout, sim_->Read());
  DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> frame, Frame(readout, &state_));
  mocap_ = setup_.layout.mocap;
  steps_ = 0;
  reset_ = true;
  // the first observation repeats the current frame as the previous one (MetaWorld v3)
  previous_frame_ = frame;
  std::vector<double> obs = frame;
  obs.insert(obs.end(), frame.begin(), frame.end());
  obs.insert(obs.end(), setup_.goal.begin(), setup_.goal.end());
  return obs;
}

Expected<StepResult> TaskEnv::Step(const std::vector<double>& action) {
  if (!reset_) return FailedPreconditionError("TaskEnv::Step before Reset; call Reset(seed) first");
  if (action.size() != 4) {
    return InvalidArgumentError("action has " + std::to_string(action.size()) +
                                " values; expected 4: [dx, dy, dz, grip] in [-1, 1]");
  }
  for (size_t i = 0; i < 4; ++i) {
    if (!std::isfinite(action[i])) {
      return InvalidArgumentError("action[" + std::to_string(i) + "] is " + std::to_string(action[i]) +
                                  "; every action value must be finite");
    }
  }
  if (steps_ >= task_->horizon) {
    return OutOfRangeError("task '" + task_->info.name + "': the episode is over (horizon " +
                           std::to_string(task_->horizon) + " steps); call Reset to start another");
  }
  // move the mocap by at most 1 cm per axis, inside the task's box
  mocap_ = AdvanceMocap(mocap_, {action[0], action[1], action[2]}, scene_.gripper);
  Control control;
  control.mocap = mocap_;
  control.grip = std::clamp(action[3], -1.0, 1.0);
  Status stepped = sim_->Step(control);
  if (!stepped.ok()) return stepped.WithPrefix("task '" + task_->info.name + "' step " + std::to_string(steps_ + 1));
  ++steps_;
  DEMOGEN_ASSIGN_OR_RETURN(Readout readout, sim_->Read());
  DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> frame, Frame(readout, &state_));
  StepResult result;
  result.step = steps_;
  result.observation = frame;
  result.observation.insert(result.observation.end(), previous_frame_.begin(), previous_frame_.end());
  result.observation.insert(result.observation.end(), setup_.goal.begin(), setup_.goal.end());
  previous_frame_ = std::move(frame);
  // success and reward from the task's predicate
  DEMOGEN_ASSIGN_OR_RETURN(result.success_distance, task_->SuccessDistance(state_));
  result.success = result.success_distance <= task_->success.threshold;
  result.reward = -result.success_distance;
  return result;
}

}  // namespace demogen::core::tasks
