// demogen/core/tasks/task_definition.h: one benchmark task as data.
//
// A TaskDefinition is read from a TOML task file (configs/tasks/<name>.toml, which includes
// shared assets from configs/tasks/common/). It holds everything simulator-neutral about the
// task: the scene, the per-episode randomisation, the observation point, the target, the
// success predicate and the scripted expert's phases. Backends only ever see the Scene and
// the Layout; the rest is interpreted by core (TaskEnv, Expert).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "demogen/core/tasks/expression.h"
#include "demogen/scene.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core::tasks {

/// A uniformly drawn 3-vector, available to placement and goal expressions by `name`.
struct RandomVariable {
  std::string name;
  Vec3 low{0, 0, 0};
  Vec3 high{0, 0, 0};
};

/// Where obs[4:7] and obs[7:11] come from.
struct ObservationSpec {
  enum class QuatSource { kZeros, kConstant, kBody };
  std::string site;  // obs[4:7] = world position of this scene site
  QuatSource quat_source = QuatSource::kZeros;
  std::string quat_body;             // kBody: the body whose world orientation is used
  Quat quat_post{1, 0, 0, 0};        // kBody: multiplied on the right (body_quat * post)
  Quat quat_constant{1, 0, 0, 0};    // kConstant: (w, x, y, z)
  bool xyzw = false;                 // write (x, y, z, w) instead of (w, x, y, z)
};

/// success = |point - target| over `axes` <= threshold (Euclidean over the selected axes).
struct SuccessSpec {
  Expression point;   // over hand, tcp, obj, goal (default "obj")
  Expression target;  // default "goal"
  std::array<bool, 3> axes{true, true, true};
  double threshold = 0.05;
};

/// One phase of a stateless scripted expert: the first phase whose `when` holds is used.
struct ExpertPhase {
  Expression when;    // empty: always
  Expression target;  // the waypoint for the hand origin
  Expression grip;    // the gripper command in [-1, 1]
  double gain = 10;   // action_xyz = clip(gain * (target - hand), -1, 1)
};

/// A named point or value computed from the observation before the phases are checked.
struct ExpertPoint {
  std::string name;
  Expression value;
};

struct ExpertSpec {
  std::vector<ExpertPoint> points;
  std::vector<ExpertPhase> phases;
};

/// A body placement evaluated per episode from the random variables.
struct Placement {
  std::string body;
  Expression position;  // in the parent frame
};

/// What one seeded episode starts from.
struct EpisodeSetup {
  Layout layout;
  Vec3 goal{0, 0, 0};
  std::vector<std::pair<std::string, Vec3>> variables;  // the random draws, in file order
  int draws = 0;  // how many rejection-sampling rounds it took
};

/// The task's readings at one instant, as the success predicate and the reward see them.
struct TaskState {
  Vec3 hand{0, 0, 0};
  Vec3 tcp{0, 0, 0};
  Vec3 obj{0, 0, 0};
  Vec3 goal{0, 0, 0};
};

/// A benchmark task. Copyable.
class TaskDefinition {
 public:
  TaskInfo info;
  std::string source_file;  // the task file it was loaded from
  int horizon = 500;
  Scene scene;  // as described by the file (joints at their file values)
  std::vector<RandomVariable> random;
  Expression reject_if;  // optional: redraw while true (e.g. "xy_dist(obj, goal) < 0.15")
  std::vector<Placement> placements;
  Expression goal;        // [goal] position: the target, over the random variables
  std::string goal_site;  // [goal] marker: a world site moved to the goal each episode ("" = none)
  ObservationSpec observation;
  SuccessSpec success;
  ExpertSpec expert;
  /// [plan]: the demonstration in the plan vocabulary of demogen/plan.h (what a planner may
  /// learn from when this task is a few-shot example). Empty when the file has none.
  MotionPlan plan;

  /// The Scene a simulator builds (the file's scene with its name set to the task's).
  Scene BuildScene() const;

  /// The placement of episode `seed`: random draws (std::mt19937_64 with a portable uniform
  /// mapping, so identical on every standard library), body placements, initial joint values,
  /// the goal marker and the hand start. FailedPrecondition if rejection sampling fails.
  Expected<EpisodeSetup> SampleEpisode(uint64_t seed) const;
  /// SampleEpisode(seed).layout.
  Expected<Layout> SampleLayout(uint64_t seed) const;

  /// |point - target| over the success axes (the quantity compared with the threshold).
  Expected<double> SuccessDistance(const TaskState& state) const;
  /// SuccessDistance(state) <= success.threshold.
  Expected<bool> IsSuccess(const TaskState& state) const;
};

/// Reads one task file (and everything it includes). InvalidArgument / NotFound name the
/// file, line and dotted key, and say how to fix it.
Expected<TaskDefinition> LoadTaskFile(const std::string& path);

/// The same from text; `name` stands for the file's path (includes resolve relative to it).
Expected<TaskDefinition> LoadTaskText(std::string_view text, const std::string& name);

/// Uniform double in [0, 1) from the top 53 bits of one mt19937_64 draw.
double UniformUnit(uint64_t bits);

}  // namespace demogen::core::tasks
