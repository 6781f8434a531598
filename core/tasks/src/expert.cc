// Scripted experts: phase selection from the observation, ε-greedy noise, and seeded runs.
#include "demogen/core/tasks/expert.h"

#include <algorithm>
#include <cmath>

namespace demogen::core::tasks {

Expected<Environment> Expert::PointsFor(const std::vector<double>& obs) const {
  if (obs.size() != ObservationLayout::kSize) {
    return InvalidArgumentError("expert of '" + task_->info.name + "': observation has " + std::to_string(obs.size()) +
                                " values; expected 39");
  }
  Environment env;
  Vec3 hand{obs[0], obs[1], obs[2]};
  env.SetVec("hand", hand);
  env.SetScalar("grip", obs[ObservationLayout::kGripper]);
  env.SetVec("obj", {obs[4], obs[5], obs[6]});
  env.SetVec("goal", {obs[36], obs[37], obs[38]});
  env.SetVec("tcp", {hand[0], hand[1], hand[2] - task_->scene.gripper.tip_offset});
  // named points, each may use the ones before it
  for (const ExpertPoint& p : task_->expert.points) {
    auto v = p.value.Evaluate(env);
    if (!v.ok()) return v.status().WithPrefix(task_->source_file + ": expert point " + p.name);
    env.Set(p.name, *v);
  }
  return env;
}

Expected<int> Expert::Phase(const std::vector<double>& obs) const {
  DEMOGEN_ASSIGN_OR_RETURN(Environment env, PointsFor(obs));
  return PhaseIn(env);
}

Expected<int> Expert::PhaseIn(const Environment& env) const {
  const auto& phases = task_->expert.phases;
  if (phases.empty()) {
    return FailedPreconditionError(task_->source_file + ": task '" + task_->info.name +
                                   "' has no [expert] (a scripted expert), so it cannot be collected, run as an expert "
                                   "or shown as a few-shot example; plan and evaluate it zero-shot, or add [expert] "
                                   "with [[expert.phases]]");
  }
  for (size_t i = 0; i < phases.size(); ++i) {
    if (phases[i].when.empty()) return static_cast<int>(i);
    auto w = phases[i].when.EvaluateScalar(env);
    if (!w.ok()) return w.status().WithPrefix(task_->source_file + ": expert.phases[" + std::to_string(i) + "].when");
    if (*w != 0) return static_cast<int>(i);
  }
  return static_cast<int>(phases.size()) - 1;
}

Expected<std::vector<double>> Expert::Act(const std::vector<double>& obs) const {
  DEMOGEN_ASSIGN_OR_RETURN(Environment env, PointsFor(obs));
  DEMOGEN_ASSIGN_OR_RETURN(int index, PhaseIn(env));
  const ExpertPhase& phase = task_->expert.phases[static_cast<size_t>(index)];
  const std::string where = task_->source_file + ": expert.phases[" + std::to_string(index) + "]";
  auto target = phase.target.EvaluateVec(env);
  if (!target.ok()) return target.status().WithPrefix(where + ".target");
  auto grip = phase.grip.EvaluateScalar(env);
  if (!grip.ok()) return grip.status().WithPrefix(where + ".grip");
  std::vector<double> action(4);
  for (size_t i = 0; i < 3; ++i) action[i] = std::clamp(phase.gain * ((*target)[i] - obs[i]), -1.0, 1.0);
  action[3] = std::clamp(*grip, -1.0, 1.0);
  return action;
}

Expected<Vec3> Expert::Target(const std::vector<double>& obs, std::optional<int> in_phase) const {
  DEMOGEN_ASSIGN_OR_RETURN(Environment env, PointsFor(obs));
  int index = 0;
  if (in_phase) {
    if (*in_phase < 0 || *in_phase >= static_cast<int>(task_->expert.phases.size())) {
      return InvalidArgumentError(task_->source_file + ": the expert has no phase " + std::to_string(*in_phase));
    }
    index = *in_phase;
  } else {
    DEMOGEN_ASSIGN_OR_RETURN(index, PhaseIn(env));
  }
  auto target = task_->expert.phases[static_cast<size_t>(index)].target.EvaluateVec(env);
  if (!target.ok()) {
    return target.status().WithPrefix(task_->source_file + ": expert.phases[" + std::to_string(index) + "].target");
  }
  return *target;
}

Expected<std::vector<double>> EpsilonGreedyExpert::Act(const std::vector<double>& obs) {
  DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> action, expert_.Act(obs));
  if (held_left_ > 0) {  // a held random action: no draw this step
    --held_left_;
    return held_;
  }
  // one draw decides, four more give the random action (drawn only when used)
  if (epsilon_ > 0 && UniformUnit(rng_()) < epsilon_) {
    for (double& a : action) a = 2.0 * UniformUnit(rng_()) - 1.0;
    if (hold_ > 1) {
      held_ = action;
      held_left_ = hold_ - 1;
    }
  }
  return action;
}

PlayController::PlayController(const TaskDefinition* task, const Settings& settings, uint64_t seed)
    : settings_(settings), rng_(seed) {
  if (task != nullptr) gripper_ = task->scene.gripper;
  for (size_t i = 0; i < 3; ++i) {
    settings_.low[i] = std::max(settings_.low[i], gripper_.mocap_low[i]);
    settings_.high[i] = std::min(settings_.high[i], gripper_.mocap_high[i]);
    if (settings_.high[i] < settings_.low[i]) settings_.high[i] = settings_.low[i];
  }
  if (task != nullptr && settings_.prefix > 0) {
    expert_.emplace(*task, settings_.epsilon, ExpertNoiseSeed(seed));
    prefix_left_ = static_cast<int>(rng_() % static_cast<uint64_t>(settings_.prefix + 1));
  }
  settings_.max_segment = std::max(settings_.max_segment, 10);
}

void PlayController::NewSegment() {
  for (size_t i = 0; i < 3; ++i) {
    target_[i] = settings_.low[i] + (settings_.high[i] - settings_.low[i]) * UniformUnit(rng_());
  }
  grip_ = 2.0 * UniformUnit(rng_()) - 1.0;
  gain_ = 5.0 + 20.0 * UniformUnit(rng_());
  segment_left_ = 10 + static_cast<int>(rng_() % static_cast<uint64_t>(settings_.max_segment - 9));
}

Expected<std::vector<double>> PlayController::Act(const std::vector<double>& obs) {
  if (obs.size() < 3) {
    return InvalidArgumentError("play: observation has " + std::to_string(obs.size()) + " values; the hand needs 3");
  }
  const Vec3 hand{obs[0], obs[1], obs[2]};
  if (!started_) {  // the episode starts with the hand on its mocap target
    mocap_ = hand;
    last_hand_ = hand;
    started_ = true;
  }
  std::vector<double> action(4);
  if (prefix_left_ > 0 && expert_) {
    --prefix_left_;
    DEMOGEN_ASSIGN_OR_RETURN(action, expert_->Act(obs));
  } else {
    auto distance = [](const Vec3& a, const Vec3& b) {
      return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
    };
    // blocked: the hand lags the mocap by more than 3 cm and has (nearly) stopped, or by more
    // than 6 cm (a free hand at full speed lags it by about 2.5 cm)
    const double lag = distance(hand, mocap_), speed = distance(hand, last_hand_);
    if (!returning_ && ((lag > 0.03 && speed < 0.003) || lag > 0.06)) returning_ = true;
    if (returning_ && distance(hand, mocap_) < 0.01) {
      returning_ = false;
      segment_left_ = 0;
    }
    if (!returning_ && (segment_left_ <= 0 || distance(target_, mocap_) < 0.005)) NewSegment();
    const Vec3 goal = returning_ ? hand : target_;
    const double gain = returning_ ? 50.0 : gain_;
    for (size_t i = 0; i < 3; ++i) action[i] = std::clamp(gain * (goal[i] - mocap_[i]), -1.0, 1.0);
    action[3] = grip_;
    --segment_left_;
  }
  mocap_ = AdvanceMocap(mocap_, {action[0], action[1], action[2]}, gripper_);
  last_hand_ = hand;
  return action;
}

Expected<ExpertRun> RunExpert(TaskEnv& env, int episodes, uint64_t first_seed, double epsilon, bool stop_at_success) {
  ExpertRun run;
  run.task = env.task().info.name;
  for (int e = 0; e < episodes; ++e) {
    uint64_t seed = first_seed + static_cast<uint64_t>(e);
    DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> obs, env.Reset(seed));
    // the noise stream is independent of the layout stream of the same seed
    EpsilonGreedyExpert expert(env.task(), epsilon, ExpertNoiseSeed(seed));
    ExpertEpisode ep;
    ep.seed = seed;
    for (int t = 0; t < env.task().horizon; ++t) {
      DEMOGEN_ASSIGN_OR_RETURN(std::vector<double> action, expert.Act(obs));
      DEMOGEN_ASSIGN_OR_RETURN(StepResult r, env.Step(action));
      obs = std::move(r.observation);
      ep.final_success = r.success;
      ep.final_distance = r.success_distance;
      if (r.success && !ep.success) {
        ep.success = true;
        ep.first_success = r.step;
        if (stop_at_success) break;
      }
    }
    ++run.episodes;
    if (ep.success) ++run.successes;
    run.details.push_back(ep);
  }
  return run;
}

}  // namespace demogen::core::tasks
