// demogen/core/tasks/play_scene.h: scenes assembled at random from the asset library, for
// task-agnostic robot play.
//
// A dynamics labeler trained on the few-shot tasks' scenes learns where the hand tends to be
// in those scenes; play in scenes it has never seen as a task (a fixture and an object of the
// asset library, common/*.toml, placed, turned and opened at random) shows it the hand
// among parts in layouts no task file describes. Only the asset files are read: never a task
// file, so no goal rule, success predicate, expert or plan of any task.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "demogen/core/tasks/task_definition.h"
#include "demogen/simulator.h"
#include "demogen/status.h"

namespace demogen::core::tasks {

/// The task name every play scene carries (its episodes belong to no benchmark task).
inline constexpr const char* kPlaySceneTask = "play-scene";

/// The asset library: the shared asset files of a task directory (its common/ folder), each
/// with the bodies it adds to the arena. An asset whose top-level bodies have joints (a puck, a
/// plate on slides) is an object; one whose top-level bodies are welded to the table (a drawer
/// case, a safe, a button box) is a fixture.
struct AssetLibrary {
  struct Asset {
    std::string file;                     // path relative to the task directory ("common/drawer.toml")
    std::vector<std::string> root_bodies;  // top-level bodies it adds to the arena
    std::vector<std::string> bodies;       // every body it adds
    bool object = false;
  };
  std::string task_directory;  // absolute
  std::string arena;           // the arena file every scene includes ("common/arena.toml")
  std::vector<Asset> fixtures;
  std::vector<Asset> objects;
  /// (fixture, object) index pairs that load together (two assets may use one joint or body
  /// name: the drawer and the plate both name a slide goal_slidey).
  std::vector<std::pair<size_t, size_t>> pairs;

  /// Reads every *.toml of `task_directory`/common except the arena. NotFound when the folder
  /// or the arena is missing; InvalidArgument (naming the file) when an asset does not load or
  /// no fixture and object load together.
  static Expected<AssetLibrary> Load(const std::string& task_directory);
};

/// How a play scene is drawn.
struct PlaySceneSettings {
  double fixture_shift_x = 0.2;      // the fixture moves by up to this along x (metres) ...
  double fixture_shift_y = 0.06;     // ... and by [0, this] away from the robot along y
  double fixture_yaw = 0.5;          // and turns by up to this about z (radians)
  Vec3 object_low{-0.25, 0.50, 0};   // the object's position is drawn in this box (z: its own)
  Vec3 object_high{0.25, 0.65, 0};
};

/// The play scene of `seed`: the arena and a fixture and an object, a pair drawn uniformly from
/// the library's pairs, the fixture moved and turned, the object placed, and every limited joint of the
/// fixture (a drawer's slide, a door's hinge, a window's sash; not a spring-loaded button, which
/// springs back) started at a uniform draw within its range, and the assets' world sites (the
/// goal markers a task moves to its goal) hidden. The fixture's file is merged last, so its own
/// settings (a window's hand start) hold. Its TaskDefinition has no task: name kPlaySceneTask,
/// instruction "play", a goal no hand reaches (success never holds) and no expert (robot play
/// acts: PlayController with prefix 0). `assets` receives the fixture's and the object's files.
/// Deterministic per seed and library.
Expected<TaskDefinition> AssemblePlayScene(const AssetLibrary& library, uint64_t seed,
                                           const PlaySceneSettings& settings = {},
                                           std::vector<std::string>* assets = nullptr);

class TaskEnv;

/// Whether the play scene `env` was built from settles: after Reset(seed) and `steps` control
/// steps with the hand held still, the hand is within 2 x `tolerance_m` of where it started,
/// each top-level body of `object` rests within `tolerance_m` of where the scene put it, and
/// each joint of `fixture` (but a spring-loaded one) within 5 x `tolerance_m` (m or rad) of the
/// value it was opened to. An object placed where an open door's leaf sweeps is thrown out of
/// the overlap, a hand started inside a sash is pushed away; such a scene is drawn again. Leaves
/// the environment mid-episode (reset it before use).
Expected<bool> PlaySceneSettles(TaskEnv& env, const AssetLibrary::Asset& fixture, const AssetLibrary::Asset& object,
                                uint64_t seed, int steps = 40, double tolerance_m = 0.01);

/// The first play scene from `seed` on that settles on `sim` (a seed whose scene does not is
/// skipped): the scene, its assets and the seed it was drawn from. FailedPrecondition when
/// `max_tries` seeds in a row do not settle.
struct SettledPlayScene {
  TaskDefinition scene;
  std::vector<std::string> assets;
  uint64_t seed = 0;  // the scene's seed (and the episode's layout seed)
};
Expected<SettledPlayScene> NextSettledPlayScene(Simulator& sim, const AssetLibrary& library, uint64_t seed,
                                                const PlaySceneSettings& settings = {}, int max_tries = 100);

}  // namespace demogen::core::tasks
