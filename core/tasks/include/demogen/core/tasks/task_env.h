// demogen/core/tasks/task_env.h: a task on a simulator backend, with MetaWorld semantics.
#pragma once

#include <cstdint>
#include <vector>

#include "demogen/core/tasks/task_definition.h"
#include "demogen/scene.h"
#include "demogen/simulator.h"
#include "demogen/status.h"

namespace demogen::core::tasks {

/// Indices of the 39-D observation (MetaWorld v2 layout, spec §5).
struct ObservationLayout {
  static constexpr size_t kSize = 39;
  static constexpr size_t kFrame = 18;   // one frame: hand 3, gripper 1, object 7, 2nd object 7
  static constexpr size_t kHand = 0;     // [0, 3)
  static constexpr size_t kGripper = 3;  // openness in [0, 1]
  static constexpr size_t kObject = 4;   // [4, 7)
  static constexpr size_t kQuat = 7;     // [7, 11)
  static constexpr size_t kPrevious = 18;  // [18, 36): the previous frame
  static constexpr size_t kGoal = 36;      // [36, 39)
};

/// The result of one step.
struct StepResult {
  std::vector<double> observation;  // 39-D
  double reward = 0;                // -|obs point - target| over the success axes
  bool success = false;             // the task's success predicate now
  double success_distance = 0;      // the distance the predicate compares with its threshold
  int step = 0;                     // steps taken so far in this episode (1 after the first)
};

/// Drives one Simulator through episodes of one task. The simulator and task must outlive it.
/// Not copyable (it holds the simulator's episode state); movable.
///
/// Reward (documented choice): the negative success distance, i.e. -|point - target| over
/// the axes the success predicate uses; 0 would be a perfect state. It is not MetaWorld's
/// shaped reward.
class TaskEnv {
 public:
  /// Builds the task's scene on `sim`. InvalidArgument when the backend refuses the scene.
  static Expected<TaskEnv> Create(Simulator& sim, const TaskDefinition& task);

  TaskEnv(TaskEnv&&) = default;
  TaskEnv& operator=(TaskEnv&&) = default;
  TaskEnv(const TaskEnv&) = delete;
  TaskEnv& operator=(const TaskEnv&) = delete;

  /// Samples the layout of `seed`, resets the simulator (which settles the hand at the
  /// task's start), and returns the first observation (previous frame = current frame).
  Expected<std::vector<double>> Reset(uint64_t seed);

  /// Applies a 4-D action [dx, dy, dz, grip]: checks size and finiteness (InvalidArgument),
  /// clips to [-1, 1], moves the mocap by 0.01 * a_xyz inside the task's mocap box, steps the
  /// simulator and evaluates the success predicate. OutOfRange past the horizon;
  /// FailedPrecondition before Reset.
  Expected<StepResult> Step(const std::vector<double>& action);

  /// The current task state (hand, TCP, observation point, goal) from the last readout.
  const TaskState& state() const { return state_; }
  const EpisodeSetup& episode() const { return setup_; }
  const TaskDefinition& task() const { return *task_; }
  const Scene& scene() const { return scene_; }
  Simulator& simulator() { return *sim_; }
  const Vec3& mocap() const { return mocap_; }
  int steps() const { return steps_; }

  /// The 18-D frame of a readout (exposed for tests and tools).
  Expected<std::vector<double>> Frame(const Readout& readout, TaskState* state) const;

 private:
  TaskEnv(Simulator& sim, const TaskDefinition& task, Scene scene);

  Simulator* sim_;
  const TaskDefinition* task_;
  Scene scene_;
  int obs_site_ = -1;   // index into Readout::sites
  int quat_body_ = -1;  // index into Readout::bodies
  EpisodeSetup setup_;
  TaskState state_;
  std::vector<double> previous_frame_;
  Vec3 mocap_{0, 0, 0};
  int steps_ = 0;
  bool reset_ = false;
};

/// The task state of `readout`, a readout of `task.BuildScene()` in an episode whose goal is
/// `goal` (EpisodeSetup::goal): what TaskEnv computes after every step, for code that watches
/// a simulator someone else drives. InternalError when the readout does not fit the scene.
Expected<TaskState> TaskStateOf(const TaskDefinition& task, const Readout& readout, const Vec3& goal);

}  // namespace demogen::core::tasks
