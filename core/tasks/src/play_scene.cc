// Scenes assembled at random from the asset library, for task-agnostic robot play.
#include "demogen/core/tasks/play_scene.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "demogen/core/tasks/task_env.h"
#include "demogen/core/text.h"
#include "demogen/kinematics.h"

namespace demogen::core::tasks {
namespace fs = std::filesystem;

namespace {

constexpr const char* kArenaFile = "common/arena.toml";

// What a play scene needs to be a TaskDefinition besides its scene: a goal no hand reaches (the
// success predicate never holds) and an observation point out of view below the floor; no expert
// (robot play acts). None of it is read from a task.
std::string SceneText(const std::vector<std::string>& includes) {
  std::string text = "include = [";
  for (size_t i = 0; i < includes.size(); ++i) text += (i > 0 ? ", \"" : "\"") + includes[i] + "\"";
  text += "]\n";
  text += std::string("name = \"") + kPlaySceneTask + "\"\ngroup = \"play\"\ninstruction = \"play\"\n";
  text += R"toml(
[[sites]]
name = "play_scene_point"
pos = [0, 0.6, -1.0]
radius = 0.001
visible = false

[goal]
position = "vec(0, 0.6, -10)"

[observation]
site = "play_scene_point"

[success]
point = "hand"
threshold = 0.000001
)toml";
  return text;
}

Expected<TaskDefinition> LoadScene(const std::string& task_directory, const std::vector<std::string>& includes) {
  return LoadTaskText(SceneText(includes), (fs::path(task_directory) / "play-scene.toml").string());
}

std::set<std::string> BodyNames(const Scene& scene) {
  std::set<std::string> names;
  for (const Body& b : scene.bodies) names.insert(b.name);
  return names;
}

// moves an asset's top-level bodies together: by `shift`, turned by `yaw` about the first one
void MoveRigidly(Scene& scene, const std::vector<std::string>& roots, const Vec3& shift, double yaw) {
  const int first = roots.empty() ? -1 : FindBody(scene, roots.front());
  if (first < 0) return;
  const Vec3 pivot = scene.bodies[first].pose.pos;
  const Quat turn = AxisAngle({0, 0, 1}, yaw);
  for (const std::string& name : roots) {
    const int i = FindBody(scene, name);
    if (i < 0) continue;
    Pose& pose = scene.bodies[i].pose;
    pose.pos = Add(Add(pivot, shift), Rotate(turn, Sub(pose.pos, pivot)));
    pose.quat = Multiply(turn, pose.quat);
  }
}

}  // namespace

Expected<AssetLibrary> AssetLibrary::Load(const std::string& task_directory) {
  AssetLibrary library;
  library.task_directory = fs::absolute(task_directory).lexically_normal().string();
  library.arena = kArenaFile;
  const fs::path common = fs::path(library.task_directory) / "common";
  std::error_code ec;
  if (!fs::is_directory(common, ec)) {
    return NotFoundError("asset library '" + common.string() +
                         "' does not exist; play scenes are assembled from the shared asset files of a task directory "
                         "(configs/tasks/common)");
  }
  if (!fs::is_regular_file(fs::path(library.task_directory) / kArenaFile, ec)) {
    return NotFoundError("asset library '" + common.string() + "' has no arena.toml, the table every scene stands on");
  }
  auto arena = LoadScene(library.task_directory, {library.arena});
  if (!arena.ok()) return arena.status().WithPrefix("asset library: the arena");
  const std::set<std::string> arena_bodies = BodyNames(arena->scene);

  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(common)) {
    if (entry.is_regular_file() && entry.path().extension() == ".toml" && entry.path().filename() != "arena.toml") {
      files.push_back("common/" + entry.path().filename().string());
    }
  }
  std::sort(files.begin(), files.end());
  for (const std::string& file : files) {
    auto scene = LoadScene(library.task_directory, {library.arena, file});
    if (!scene.ok()) return InvalidArgumentError("asset library: " + file + " does not load: " + scene.status().message());
    Asset asset;
    asset.file = file;
    for (const Body& b : scene->scene.bodies) {
      if (arena_bodies.count(b.name) > 0) continue;
      asset.bodies.push_back(b.name);
      if (!b.parent.empty()) continue;
      asset.root_bodies.push_back(b.name);
      asset.object = asset.object || !b.joints.empty();
    }
    if (asset.root_bodies.empty()) continue;  // adds nothing to the arena
    (asset.object ? library.objects : library.fixtures).push_back(std::move(asset));
  }
  for (size_t f = 0; f < library.fixtures.size(); ++f) {
    for (size_t o = 0; o < library.objects.size(); ++o) {
      if (LoadScene(library.task_directory, {library.arena, library.objects[o].file, library.fixtures[f].file}).ok()) {
        library.pairs.emplace_back(f, o);
      }
    }
  }
  if (library.pairs.empty()) {
    return InvalidArgumentError("asset library '" + common.string() + "' holds " + std::to_string(library.fixtures.size()) +
                                " fixtures and " + std::to_string(library.objects.size()) +
                                " objects, and no fixture and object that load together; a play scene needs one of each");
  }
  return library;
}

Expected<TaskDefinition> AssemblePlayScene(const AssetLibrary& library, uint64_t seed, const PlaySceneSettings& settings,
                                           std::vector<std::string>* assets) {
  if (library.pairs.empty()) {
    return FailedPreconditionError("play scene: the asset library is empty; load it with AssetLibrary::Load");
  }
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  auto uniform = [&rng] { return UniformUnit(rng()); };
  const size_t n = library.pairs.size();
  const auto [f, o] = library.pairs[std::min(n - 1, static_cast<size_t>(uniform() * static_cast<double>(n)))];
  const AssetLibrary::Asset& fixture = library.fixtures[f];
  const AssetLibrary::Asset& object = library.objects[o];
  // the fixture last: its own settings (a window's or a faucet's hand start) win over the
  // arena's, which the object's file includes again
  DEMOGEN_ASSIGN_OR_RETURN(TaskDefinition scene,
                           LoadScene(library.task_directory, {library.arena, object.file, fixture.file}));

  const Vec3 fixture_shift{settings.fixture_shift_x * (2 * uniform() - 1), settings.fixture_shift_y * uniform(), 0};
  MoveRigidly(scene.scene, fixture.root_bodies, fixture_shift, settings.fixture_yaw * (2 * uniform() - 1));
  if (const int first = FindBody(scene.scene, object.root_bodies.front()); first >= 0) {
    Vec3 shift{0, 0, 0};
    for (size_t i = 0; i < 2; ++i) {
      const double at = settings.object_low[i] + (settings.object_high[i] - settings.object_low[i]) * uniform();
      shift[i] = at - scene.scene.bodies[first].pose.pos[i];
    }
    MoveRigidly(scene.scene, object.root_bodies, shift, 0);
  }

  // every limited joint of the fixture starts anywhere in its range (an object's joints place
  // it: the plate's slides span 60 cm, which would put it anywhere on the table)
  const std::set<std::string> fixture_bodies(fixture.bodies.begin(), fixture.bodies.end());
  for (Body& b : scene.scene.bodies) {
    if (fixture_bodies.count(b.name) == 0) continue;
    for (Joint& j : b.joints) {
      // a spring-loaded joint (the button) springs back to rest: left where its file puts it
      if (j.type == JointType::kFree || !j.limited || !(j.lower < j.upper) || j.stiffness > 0) continue;
      j.initial = j.lower + (j.upper - j.lower) * uniform();
    }
  }
  // a world site of an asset is a task's goal marker, moved to the goal each episode; a play
  // scene has no goal, and a marker floating where the file put it is nothing a task shows
  for (Site& site : scene.scene.sites) {
    if (site.body.empty()) site.visible = false;
  }
  scene.source_file = "play scene " + std::to_string(seed) + " (" + fixture.file + ", " + object.file + ")";
  if (assets != nullptr) *assets = {fixture.file, object.file};
  return scene;
}

Expected<bool> PlaySceneSettles(TaskEnv& env, const AssetLibrary::Asset& fixture, const AssetLibrary::Asset& object,
                                uint64_t seed, int steps, double tolerance_m) {
  DEMOGEN_RETURN_IF_ERROR(env.Reset(seed).status());
  for (int t = 0; t < steps; ++t) DEMOGEN_RETURN_IF_ERROR(env.Step({0, 0, 0, -1}).status());
  DEMOGEN_ASSIGN_OR_RETURN(Readout readout, env.simulator().Read());
  const std::vector<Body>& bodies = env.scene().bodies;
  if (readout.bodies.size() != bodies.size()) {
    return InternalError("play scene: the simulator read " + std::to_string(readout.bodies.size()) + " bodies of " +
                         std::to_string(bodies.size()));
  }
  auto distance = [](const Vec3& a, const Vec3& b) { return Norm(Sub(a, b)); };
  // the hand where it started (not caught in a leaf or a sash)
  if (distance(readout.hand, env.episode().layout.mocap) > 2 * tolerance_m) return false;
  auto in = [](const std::vector<std::string>& names, const std::string& name) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  size_t q = 0;  // index into readout.joints: the bodies' joints in scene order, a free joint 7 values
  for (size_t b = 0; b < bodies.size(); ++b) {
    // the object where it was put (not thrown out of an overlap)
    if (in(object.root_bodies, bodies[b].name) && distance(readout.bodies[b].pos, bodies[b].pose.pos) > tolerance_m) {
      return false;
    }
    for (const Joint& j : bodies[b].joints) {
      const size_t width = j.type == JointType::kFree ? 7 : 1;
      if (q + width > readout.joints.size()) {
        return InternalError("play scene: the simulator read " + std::to_string(readout.joints.size()) +
                             " joint values, fewer than the scene's joints");
      }
      // the fixture's parts as they were opened (not pushed by the object or the hand)
      if (in(fixture.bodies, bodies[b].name) && width == 1 && j.stiffness == 0 &&
          std::abs(readout.joints[q] - j.initial) > 5 * tolerance_m) {
        return false;
      }
      q += width;
    }
  }
  return true;
}

Expected<SettledPlayScene> NextSettledPlayScene(Simulator& sim, const AssetLibrary& library, uint64_t seed,
                                                const PlaySceneSettings& settings, int max_tries) {
  for (int tries = 0; tries < max_tries; ++tries, ++seed) {
    SettledPlayScene out;
    out.seed = seed;
    DEMOGEN_ASSIGN_OR_RETURN(out.scene, AssemblePlayScene(library, seed, settings, &out.assets));
    auto find = [&](const std::vector<AssetLibrary::Asset>& assets, const std::string& file) {
      return std::find_if(assets.begin(), assets.end(), [&](const AssetLibrary::Asset& a) { return a.file == file; });
    };
    const auto fixture = find(library.fixtures, out.assets[0]);
    const auto object = find(library.objects, out.assets[1]);
    if (fixture == library.fixtures.end() || object == library.objects.end()) {
      return InternalError("play scene: " + out.assets[0] + " or " + out.assets[1] + " is not in the library");
    }
    DEMOGEN_ASSIGN_OR_RETURN(TaskEnv env, TaskEnv::Create(sim, out.scene));
    DEMOGEN_ASSIGN_OR_RETURN(bool settles, PlaySceneSettles(env, *fixture, *object, seed));
    if (settles) return out;
  }
  return FailedPreconditionError("play scene: " + std::to_string(max_tries) + " scenes in a row from seed " +
                                std::to_string(seed - static_cast<uint64_t>(max_tries)) +
                                " did not settle (an object or the hand where a fixture stands, a part pushed "
                                "out of place): the library's fixtures leave no room in front of them");
}

}  // namespace demogen::core::tasks
