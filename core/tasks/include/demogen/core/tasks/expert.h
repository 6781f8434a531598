// demogen/core/tasks/expert.h: the scripted experts of the task files, and the runs that
// measure them.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "demogen/core/tasks/task_definition.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/status.h"

namespace demogen::core::tasks {

/// A stateless scripted expert: every call recomputes the phase from the observation alone
/// (hand = obs[0:3], grip = obs[3], obj = obs[4:7], goal = obs[36:39], tcp = hand - tip
/// offset), like MetaWorld's policies. Copyable; holds a pointer to the task.
class Expert {
 public:
  explicit Expert(const TaskDefinition& task) : task_(&task) {}

  /// The action [dx, dy, dz, grip] for a 39-D observation: the first phase whose `when`
  /// holds gives target and grip; action_xyz = clip(gain * (target - hand), -1, 1).
  Expected<std::vector<double>> Act(const std::vector<double>& observation) const;

  /// The index of the phase Act would use (for tests and tools).
  Expected<int> Phase(const std::vector<double>& observation) const;

  /// The waypoint the phase Act would use aims the hand at; with `in_phase`, the waypoint that
  /// phase aims at for this observation, whether or not its `when` holds (InvalidArgument for a
  /// phase the expert lacks).
  Expected<Vec3> Target(const std::vector<double>& observation, std::optional<int> in_phase = std::nullopt) const;

 private:
  Expected<Environment> PointsFor(const std::vector<double>& observation) const;
  // the phase for points already computed from the observation
  Expected<int> PhaseIn(const Environment& env) const;

  const TaskDefinition* task_;
};

/// The expert with ε-greedy exploration: with probability epsilon an action is replaced by a
/// uniform draw in [-1, 1]^4 (the paper's data-collection noise). With hold > 1 a drawn random
/// action is kept for `hold` steps (the expert resumes after), so the noise moves the hand and
/// the fingers visibly instead of jittering them for one step; hold = 1 is the paper's noise,
/// draw for draw. Deterministic per seed. Copyable.
class EpsilonGreedyExpert {
 public:
  EpsilonGreedyExpert(const TaskDefinition& task, double epsilon, uint64_t seed, int hold = 1)
      : expert_(task), epsilon_(epsilon), hold_(hold < 1 ? 1 : hold), rng_(seed) {}

  Expected<std::vector<double>> Act(const std::vector<double>& observation);
  double epsilon() const { return epsilon_; }
  int hold() const { return hold_; }

 private:
  Expert expert_;
  double epsilon_;
  int hold_;
  std::mt19937_64 rng_;
  std::vector<double> held_;  // the random action being held
  int held_left_ = 0;         // steps it is still applied
};

/// Task-agnostic robot play, for a dynamics labeler's training data: reaches toward random
/// targets with random gripper commands, reading nothing of the task but the hand (obs[0:3])
/// and its gripper's mocap range. Each segment draws a target uniformly in the box [low, high],
/// a gripper command in [-1, 1], a gain in [5, 25] and a length of 10 .. max_segment steps. It
/// steers the mocap target (which it follows through AdvanceMocap from the hand's first
/// position): actions are clip(gain * (target - mocap), -1, 1). When the hand lags the mocap by
/// more than 3 cm and has stopped, or by more than 6 cm (blocked by a contact; a free hand at
/// full speed lags it by about 2.5 cm), the segment ends and the mocap returns to the hand
/// before the next one, so a blocked reach never winds the weld up and flings the hand when it
/// slips. When given the task's expert, an episode first runs the epsilon-greedy expert for a
/// number of steps drawn in [0, prefix] (so play also starts from states the task's expert
/// reaches: a door ajar, a puck pushed), then plays. Deterministic per seed. Copyable.
class PlayController {
 public:
  struct Settings {
    Vec3 low{-0.35, 0.40, 0.05};
    Vec3 high{0.35, 0.90, 0.35};
    int max_segment = 120;
    int prefix = 150;
    double epsilon = 0.1;  // the expert prefix's noise
  };

  /// `task` may be null: play from the first step in the default gripper range. The box is
  /// clipped to the gripper's mocap range.
  PlayController(const TaskDefinition* task, const Settings& settings, uint64_t seed);

  Expected<std::vector<double>> Act(const std::vector<double>& observation);

 private:
  void NewSegment();

  std::optional<EpsilonGreedyExpert> expert_;
  Settings settings_;
  Gripper gripper_;
  std::mt19937_64 rng_;
  int prefix_left_ = 0;
  bool started_ = false;
  Vec3 mocap_{0, 0, 0};  // where the actions so far have put the mocap target
  Vec3 last_hand_{0, 0, 0};
  Vec3 target_{0, 0, 0};
  double grip_ = -1;
  double gain_ = 10;
  int segment_left_ = 0;
  bool returning_ = false;  // bringing the mocap back to a blocked hand
};

/// Per-episode outcome of an expert run.
/// The seed of episode `seed`'s epsilon-greedy noise stream: independent of its layout stream,
/// and the same for every job that runs the expert (experts tables and collected demos match).
inline uint64_t ExpertNoiseSeed(uint64_t seed) { return seed ^ 0x9e3779b97f4a7c15ULL; }

struct ExpertEpisode {
  uint64_t seed = 0;
  bool success = false;       // the predicate held at some step within the horizon
  int first_success = -1;     // the first step (1-based) it held, or -1
  bool final_success = false; // it held at the last step
  double final_distance = 0;
};

/// The outcome of N episodes of one task.
struct ExpertRun {
  std::string task;
  int episodes = 0;
  int successes = 0;
  std::vector<ExpertEpisode> details;
};

/// Runs `episodes` episodes (seeds first_seed, first_seed + 1, ...) of the task's expert on
/// `env` for the task's horizon, with ε-greedy noise when epsilon > 0 (the noise stream of
/// episode `seed` is seeded from the seed). Episodes stop early at the first success when
/// stop_at_success is true.
Expected<ExpertRun> RunExpert(TaskEnv& env, int episodes, uint64_t first_seed = 0, double epsilon = 0,
                              bool stop_at_success = false);

}  // namespace demogen::core::tasks
