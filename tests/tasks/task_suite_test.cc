// The task suite as data: all 22 task files load, their scenes are well formed, layouts are
// deterministic and in range, sets match the paper's folds, success predicates follow the
// spec, and bad task files get messages with file:line, the key and a fix.
#include "demogen/core/tasks/expert.h"
#include "demogen/core/tasks/play_scene.h"
#include "demogen/kinematics.h"
#include "demogen/core/tasks/task_suite.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace demogen::core::tasks {
namespace {

using ::testing::HasSubstr;

const std::string kTaskDir = DEMOGEN_SOURCE_DIR "/configs/tasks";

const std::vector<std::string>& AllTasks() {
  static const std::vector<std::string> names = {
      "button-press", "button-press-topdown", "button-press-topdown-wall", "button-press-wall",
      "reach", "reach-wall", "push", "push-wall", "door-open", "door-close", "door-lock", "door-unlock",
      "drawer-open", "drawer-close", "faucet-open", "faucet-close", "plate-slide", "plate-slide-side",
      "plate-slide-back", "plate-slide-back-side", "window-open", "window-close"};
  return names;
}

class TaskSuiteTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto loaded = TaskSuite::Load(kTaskDir);
    ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
    suite_ = new TaskSuite(std::move(*loaded));
  }
  static void TearDownTestSuite() { delete suite_; }
  const TaskDefinition& Task(const std::string& name) {
    auto t = suite_->Find(name);
    EXPECT_TRUE(t.ok()) << t.status().ToString();
    return **t;
  }
  static TaskSuite* suite_;
};
TaskSuite* TaskSuiteTest::suite_ = nullptr;

TEST_F(TaskSuiteTest, LoadsAllTwentyTwoTasks) {
  std::vector<std::string> expected = AllTasks();
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(suite_->TaskNames(), expected);
  for (const auto& name : AllTasks()) {
    const TaskDefinition& t = Task(name);
    EXPECT_EQ(t.info.name, name);
    EXPECT_FALSE(t.info.instruction.empty()) << name;
    EXPECT_EQ(t.info.group, name.substr(0, name.find('-'))) << name;
    EXPECT_EQ(t.horizon, 500) << name;
    EXPECT_FALSE(t.expert.phases.empty()) << name;
  }
  EXPECT_EQ(Task("door-open").info.instruction, "open the door");
}

TEST_F(TaskSuiteTest, SetsMatchThePapersFolds) {
  auto all = suite_->ResolveSet("all");
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 22u);
  auto f1 = *suite_->ResolveSet("fold1");
  auto f2 = *suite_->ResolveSet("fold2");
  EXPECT_THAT(f1, ::testing::UnorderedElementsAre("button-press-topdown", "button-press-wall", "reach", "push-wall",
                                                  "door-close", "door-lock", "drawer-open", "faucet-open",
                                                  "plate-slide", "plate-slide-back-side", "window-open"));
  EXPECT_THAT(f2, ::testing::UnorderedElementsAre("button-press-topdown-wall", "button-press", "reach-wall", "push",
                                                  "door-open", "door-unlock", "drawer-close", "faucet-close",
                                                  "plate-slide-back", "plate-slide-side", "window-close"));
  std::set<std::string> both(f1.begin(), f1.end());
  both.insert(f2.begin(), f2.end());
  EXPECT_EQ(both.size(), 22u);
  // every group set holds exactly the tasks of its group
  for (const std::string group : {"button", "reach", "push", "door", "drawer", "faucet", "plate", "window"}) {
    auto members = suite_->ResolveSet(group + "-group");
    ASSERT_TRUE(members.ok()) << members.status().ToString();
    for (const auto& name : AllTasks()) {
      bool in = std::find(members->begin(), members->end(), name) != members->end();
      EXPECT_EQ(in, Task(name).info.group == group) << group << " / " << name;
    }
  }
  EXPECT_EQ(*suite_->ResolveSet("reach"), std::vector<std::string>{"reach"});
}

TEST_F(TaskSuiteTest, UnknownNamesListKnownOnesAndCloseMatches) {
  auto t = suite_->Find("door-opn");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(t.status().message(), HasSubstr("unknown task 'door-opn'"));
  EXPECT_THAT(t.status().message(), HasSubstr("did you mean door-open"));
  EXPECT_THAT(t.status().message(), HasSubstr("window-close"));
  auto s = suite_->ResolveSet("fold3");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.status().message(), HasSubstr("fold1"));
  EXPECT_EQ(TaskSuite::Load("/nonexistent/tasks").status().code(), StatusCode::kNotFound);
}

TEST_F(TaskSuiteTest, ScenesAreWellFormed) {
  for (const auto& name : AllTasks()) {
    const TaskDefinition& task = Task(name);
    Scene scene = task.BuildScene();
    EXPECT_EQ(scene.name, name);
    EXPECT_DOUBLE_EQ(scene.physics.timestep, 0.0025);
    EXPECT_EQ(scene.physics.substeps, 5);
    std::set<std::string> seen;
    for (const Body& b : scene.bodies) {
      EXPECT_TRUE(b.parent.empty() || seen.count(b.parent)) << name << ": body " << b.name << " parent " << b.parent;
      EXPECT_TRUE(seen.insert(b.name).second) << name << ": duplicate body " << b.name;
      for (const Joint& j : b.joints) {
        if (j.limited) {
          EXPECT_LT(j.lower, j.upper) << name << ": " << j.name;
          EXPECT_GE(j.initial, j.lower) << name << ": " << j.name;
          EXPECT_LE(j.initial, j.upper) << name << ": " << j.name;
        }
      }
      for (const Geom& g : b.geoms) EXPECT_GT(g.size[0], 0) << name << ": " << g.name;
      double q = std::sqrt(b.pose.quat[0] * b.pose.quat[0] + b.pose.quat[1] * b.pose.quat[1] +
                           b.pose.quat[2] * b.pose.quat[2] + b.pose.quat[3] * b.pose.quat[3]);
      EXPECT_NEAR(q, 1, 1e-9) << name << ": " << b.name;
    }
    EXPECT_TRUE(seen.count("table") && seen.count("retaining_wall")) << name;
    bool obs_site = false;
    for (const Site& s : scene.sites) {
      EXPECT_TRUE(s.body.empty() || seen.count(s.body)) << name << ": site " << s.name;
      obs_site |= s.name == task.observation.site;
    }
    EXPECT_TRUE(obs_site) << name;
    // the mocap box and start position (spec §3.4)
    const Gripper& g = scene.gripper;
    bool pushes_down = name == "door-lock" || name == "door-unlock" || name.rfind("faucet", 0) == 0;
    EXPECT_DOUBLE_EQ(g.mocap_low[2], pushes_down ? -0.15 : 0.05) << name;
    EXPECT_DOUBLE_EQ(g.mocap_low[1], 0.40) << name;
    EXPECT_DOUBLE_EQ(g.mocap_high[2], 0.5) << name;
    bool near_start = name.rfind("button", 0) == 0 || name.rfind("faucet", 0) == 0 || name.rfind("window", 0) == 0;
    Vec3 init = name == "door-close" ? Vec3{-0.5, 0.6, 0.2} : near_start ? Vec3{0, 0.4, 0.2} : Vec3{0, 0.6, 0.2};
    EXPECT_EQ(g.init_pos, init) << name;
  }
}

TEST_F(TaskSuiteTest, IncludedBodiesCanBeOverriddenByName) {
  // the topdown box is turned -90 degrees about x; the horizontal one is not
  const Body* topdown = nullptr;
  for (const Body& b : Task("button-press-topdown").scene.bodies) {
    if (b.name == "box") topdown = &b;
  }
  ASSERT_NE(topdown, nullptr);
  EXPECT_NEAR(topdown->pose.quat[0], std::cos(-1.57 / 2), 1e-9);
  EXPECT_NEAR(topdown->pose.quat[1], std::sin(-1.57 / 2), 1e-9);
  // reach-wall's puck keeps its type and gets its own size
  for (const Body& b : Task("reach-wall").scene.bodies) {
    if (b.name != "obj") continue;
    ASSERT_EQ(b.geoms.size(), 1u);
    EXPECT_EQ(b.geoms[0].type, GeomType::kCylinder);
    EXPECT_DOUBLE_EQ(b.geoms[0].size[0], 0.03);
    EXPECT_DOUBLE_EQ(b.geoms[0].size[1], 0.015);
  }
  // widened ranges where success needs over-travel (spec §16), initial values per task
  auto joint = [&](const std::string& task, const std::string& name) {
    for (const Body& b : Task(task).scene.bodies) {
      for (const Joint& j : b.joints) {
        if (j.name == name) return j;
      }
    }
    ADD_FAILURE() << task << " has no joint " << name;
    return Joint{};
  };
  EXPECT_DOUBLE_EQ(joint("button-press", "btnbox_joint").lower, -0.10);
  EXPECT_DOUBLE_EQ(joint("drawer-open", "goal_slidey").lower, -0.20);
  EXPECT_DOUBLE_EQ(joint("plate-slide-side", "goal_slidex").lower, -0.4);
  EXPECT_DOUBLE_EQ(joint("door-close", "doorjoint").initial, -1.5708);
  EXPECT_DOUBLE_EQ(joint("door-open", "doorjoint").initial, 0);
  EXPECT_DOUBLE_EQ(joint("drawer-close", "goal_slidey").initial, -0.15);
  EXPECT_DOUBLE_EQ(joint("window-close", "window_slide").initial, 0.2);
  EXPECT_DOUBLE_EQ(joint("plate-slide-back", "goal_slidey").initial, 0.15);
  EXPECT_DOUBLE_EQ(joint("plate-slide-back-side", "goal_slidex").initial, -0.15);
}

TEST_F(TaskSuiteTest, LayoutsAreDeterministicAndInRange) {
  for (const auto& name : AllTasks()) {
    const TaskDefinition& task = Task(name);
    for (uint64_t seed : {0ull, 1ull, 17ull, 123456789ull}) {
      auto a = task.SampleEpisode(seed);
      auto b = task.SampleEpisode(seed);
      ASSERT_TRUE(a.ok()) << name << ": " << a.status().ToString();
      ASSERT_TRUE(b.ok());
      EXPECT_EQ(a->goal, b->goal) << name;
      EXPECT_EQ(a->layout.body_positions, b->layout.body_positions) << name;
      EXPECT_EQ(a->layout.mocap, task.scene.gripper.init_pos) << name;
      ASSERT_EQ(a->variables.size(), task.random.size());
      for (size_t i = 0; i < task.random.size(); ++i) {
        for (size_t k = 0; k < 3; ++k) {
          EXPECT_GE(a->variables[i].second[k], task.random[i].low[k]) << name;
          EXPECT_LE(a->variables[i].second[k], task.random[i].high[k]) << name;
        }
      }
      // the goal marker sits at the goal
      if (!task.goal_site.empty()) {
        ASSERT_EQ(a->layout.site_positions.size(), 1u) << name;
        EXPECT_EQ(a->layout.site_positions[0].second, a->goal) << name;
      }
    }
    // different seeds give different layouts
    EXPECT_NE(task.SampleEpisode(1)->variables, task.SampleEpisode(2)->variables) << name;
  }
}

TEST_F(TaskSuiteTest, ReachAndPushRejectCloseGoals) {
  for (const std::string name : {"reach", "reach-wall", "push"}) {
    const TaskDefinition& task = Task(name);
    int redrawn = 0;
    for (uint64_t seed = 0; seed < 200; ++seed) {
      auto e = task.SampleEpisode(seed);
      ASSERT_TRUE(e.ok());
      Vec3 obj = e->variables[0].second, goal = e->variables[1].second;
      EXPECT_GE(std::hypot(obj[0] - goal[0], obj[1] - goal[1]), 0.15) << name << " seed " << seed;
      redrawn += e->draws > 1;
    }
    if (name != "reach-wall") {
      EXPECT_GT(redrawn, 0) << name << ": the rule never fired";
    }
  }
}

TEST_F(TaskSuiteTest, GoalsFollowTheSpec) {
  auto e = Task("door-open").SampleEpisode(5);
  Vec3 door = e->variables[0].second;
  EXPECT_NEAR(e->goal[0], door[0] - 0.3, 1e-12);
  EXPECT_NEAR(e->goal[1], door[1] - 0.45, 1e-12);
  auto d = Task("drawer-open").SampleEpisode(5);
  EXPECT_NEAR(d->goal[1], 0.9 - 0.36, 1e-12);
  EXPECT_NEAR(d->goal[2], 0.09, 1e-12);
  auto p = Task("plate-slide").SampleEpisode(5);
  ASSERT_EQ(p->layout.body_positions.size(), 1u);
  EXPECT_EQ(p->layout.body_positions[0].first, "cabinet");
  EXPECT_EQ(p->layout.body_positions[0].second, p->goal);
}

TEST_F(TaskSuiteTest, SuccessPredicatesOnHandMadeStates) {
  // button-press: y only, 0.02
  const TaskDefinition& button = Task("button-press");
  TaskState s;
  s.goal = {0, 0.8, 0.115};
  s.obj = {0.5, 0.815, 0.3};  // x and z do not matter
  EXPECT_TRUE(*button.IsSuccess(s));
  s.obj[1] = 0.825;
  EXPECT_FALSE(*button.IsSuccess(s));
  EXPECT_NEAR(*button.SuccessDistance(s), 0.025, 1e-12);
  // reach: the TCP, not the hand, within 0.05
  const TaskDefinition& reach = Task("reach");
  s = {};
  s.goal = {0, 0.85, 0.2};
  s.hand = {0, 0.85, 0.245};
  s.tcp = {0, 0.85, 0.2 + 0.051};
  EXPECT_FALSE(*reach.IsSuccess(s));
  s.tcp[2] = 0.2 + 0.049;
  EXPECT_TRUE(*reach.IsSuccess(s));
  // door-open: x only, a window of 0.08 on either side
  const TaskDefinition& door = Task("door-open");
  s = {};
  s.goal = {-0.25, 0.45, 0.15};
  s.obj = {-0.25 + 0.079, 0.9, 0.15};
  EXPECT_TRUE(*door.IsSuccess(s));
  s.obj[0] = -0.25 - 0.081;
  EXPECT_FALSE(*door.IsSuccess(s));
  // faucet-open: the observation point offset by (-0.04, 0, 0.03) before comparing
  const TaskDefinition& faucet = Task("faucet-open");
  s = {};
  s.goal = {0.175, 0.8, 0.125};
  s.obj = {0.175 + 0.04, 0.8, 0.125 - 0.03};
  EXPECT_NEAR(*faucet.SuccessDistance(s), 0, 1e-12);
  // door-lock: z only, 0.02; window-open: x only, 0.05; drawer-close: 3-D 0.065
  EXPECT_EQ(Task("door-lock").success.axes, (std::array<bool, 3>{false, false, true}));
  EXPECT_DOUBLE_EQ(Task("door-lock").success.threshold, 0.02);
  EXPECT_EQ(Task("window-open").success.axes, (std::array<bool, 3>{true, false, false}));
  EXPECT_DOUBLE_EQ(Task("drawer-close").success.threshold, 0.065);
  EXPECT_DOUBLE_EQ(Task("push-wall").success.threshold, 0.07);
  EXPECT_DOUBLE_EQ(Task("button-press-wall").success.threshold, 0.03);
}

TEST(UniformUnitTest, MapsBitsToTheUnitInterval) {
  EXPECT_EQ(UniformUnit(0), 0.0);
  EXPECT_LT(UniformUnit(~0ull), 1.0);
  EXPECT_EQ(UniformUnit(1ull << 63), 0.5);
  // mt19937_64 is specified by the standard: its 10000th output of the default seed is fixed
  std::mt19937_64 rng;
  rng.discard(9999);
  EXPECT_EQ(rng(), 9981545732273789042ull);
}

// ---- bad task files --------------------------------------------------------------------------

class BadTaskFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("demogen_tasks_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_ / "common");
    std::filesystem::copy(kTaskDir + "/common", dir_ / "common", std::filesystem::copy_options::recursive | std::filesystem::copy_options::overwrite_existing);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  Status Load(const std::string& text) {
    std::string path = (dir_ / "bad.toml").string();
    std::ofstream(path) << text;
    return LoadTaskFile(path).status();
  }
  std::string Good() {
    std::ifstream in(kTaskDir + "/button-press.toml");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  std::filesystem::path dir_;
};

TEST_F(BadTaskFileTest, TheGoodFileLoadsFromACopy) { EXPECT_TRUE(Load(Good()).ok()); }

TEST_F(BadTaskFileTest, ATaskWithoutAnExpertLoadsAndItsExpertSaysWhatItCannotDo) {
  std::string text = Good();
  size_t expert = text.find("[expert]");
  ASSERT_NE(expert, std::string::npos);
  text.erase(expert);  // [expert] and the [plan] after it
  std::string path = (dir_ / "bad.toml").string();
  std::ofstream(path) << text;
  auto task = LoadTaskFile(path);
  ASSERT_TRUE(task.ok()) << task.status().ToString();
  EXPECT_TRUE(task->expert.phases.empty());
  EXPECT_TRUE(task->plan.steps.empty());
  Expert e(*task);
  auto act = e.Act(std::vector<double>(39, 0.0));
  ASSERT_FALSE(act.ok());
  EXPECT_EQ(act.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(act.status().message(), HasSubstr("has no [expert]"));
  EXPECT_THAT(act.status().message(), HasSubstr("bad.toml"));
}

TEST_F(BadTaskFileTest, UnknownKeyNamesFileLineAndSuggestion) {
  std::string text = Good();
  text.replace(text.find("threshold = 0.02"), 16, "treshold = 0.02");
  Status s = Load(text);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("bad.toml:"));
  EXPECT_THAT(s.message(), HasSubstr("success.treshold: unknown key"));
  EXPECT_THAT(s.message(), HasSubstr("did you mean 'threshold'"));
  EXPECT_THAT(s.message(), HasSubstr("success.threshold: missing"));
}

TEST_F(BadTaskFileTest, WrongTypesAndBadExpressions) {
  std::string text = Good();
  text.replace(text.find("threshold = 0.02"), 16, "threshold = \"0.02\"");
  text.replace(text.find("B = obj + vec(0, 0, -0.07)"), 26, "B = ob + vec(0, 0, -0.07)");
  Status s = Load(text);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("success.threshold: expected a number, got a string"));
  // a line number is given: the threshold is on line 28 of the copied file
  EXPECT_THAT(s.message(), ::testing::ContainsRegex("bad\\.toml:[0-9]+:[0-9]+: success\\.threshold"));

  text = Good();
  text.replace(text.find("B = obj + vec(0, 0, -0.07)"), 26, "B = ob + vec(0, 0, -0.07)");
  s = Load(text);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("unknown name 'ob'"));
  EXPECT_THAT(s.message(), HasSubstr("did you mean 'obj'"));

  text = Good();
  text.replace(text.find("target = \"vec(B.x, obj.y + 0.02, B.z)\""), 38, "target = \"vec(B.x, obj.y + 0.02\"");
  s = Load(text);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("expert.phases[1].target"));
  EXPECT_THAT(s.message(), HasSubstr("column"));
}

TEST_F(BadTaskFileTest, ReferencesAndIncludesAreChecked) {
  std::string text = Good();
  text.replace(text.find("site = \"button_face\""), 20, "site = \"button_fase\"");
  Status s = Load(text);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("observation.site: unknown site 'button_fase'"));
  EXPECT_THAT(s.message(), HasSubstr("did you mean 'button_face'"));

  text = Good() + "\n[[bodies]]\nname = \"extra\"\nparent = \"bx\"\n";
  s = Load(text);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("bodies[extra].parent: parent 'bx'"));

  text = Good();
  text.replace(text.find("common/button_box.toml"), 22, "common/buton_box.toml");
  s = Load(text);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr("include: cannot read"));
  EXPECT_THAT(s.message(), HasSubstr("bad.toml:2:"));

  text = Good() + "\n[[bodies]]\nname = \"button\"\n  [[bodies.joints]]\n  name = \"btnbox_joint\"\n  initial = 0.5\n";
  s = Load(text);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("outside range"));

  text = Good();
  text += "\n[[bodies]]\nname = \"twin\"\n  [[bodies.geoms]]\n  name = \"cap\"\n  type = \"sphere\"\n  size = [0.01]\n";
  s = Load(text);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("geom name already used in body 'button'"));
}

TEST_F(BadTaskFileTest, TheLastPhaseMustBeTheFallback) {
  std::string text = Good();
  text.replace(text.rfind("  target = \"vec(B.x, obj.y"), 0, "  when = \"hand.x > 0\"\n");
  Status s = Load(text);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("the last phase must have no 'when'"));
}

TEST_F(BadTaskFileTest, SyntaxErrorsNameTheLine) {
  Status s = Load("name = \"x\"\ngroup = [1,\n");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("bad.toml:"));
}


// ---- play scenes assembled from the asset library ----------------------------------------------

TEST(PlaySceneTest, TheLibraryIsTheSharedAssetsSortedIntoFixturesAndObjects) {
  auto library = AssetLibrary::Load(kTaskDir);
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  std::set<std::string> fixtures, objects;
  for (const auto& a : library->fixtures) fixtures.insert(a.file);
  for (const auto& a : library->objects) objects.insert(a.file);
  EXPECT_EQ(objects, (std::set<std::string>{"common/plate.toml", "common/puck.toml"}));
  for (const char* f : {"common/button_box.toml", "common/cabinet.toml", "common/door.toml", "common/door_lock.toml",
                        "common/drawer.toml", "common/faucet.toml", "common/window.toml"}) {
    EXPECT_EQ(fixtures.count(f), 1U) << f << " is not a fixture";
  }
  EXPECT_EQ(fixtures.count("common/arena.toml"), 0U);

  auto missing = AssetLibrary::Load("/nonexistent/tasks");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("/nonexistent/tasks/common"));
}

TEST(PlaySceneTest, ScenesAreDrawnPerSeedFromAssetsAloneWithTheirJointsAnywhereInRange) {
  auto library = AssetLibrary::Load(kTaskDir);
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  auto suite = TaskSuite::Load(kTaskDir);
  ASSERT_TRUE(suite.ok());
  std::set<std::string> used;
  int joints_moved = 0, fixtures_moved = 0;
  bool window_seen = false;
  for (uint64_t seed = 0; seed < 60; ++seed) {
    std::vector<std::string> assets;
    auto scene = AssemblePlayScene(*library, seed, {}, &assets);
    ASSERT_TRUE(scene.ok()) << "seed " << seed << ": " << scene.status().ToString();
    ASSERT_EQ(assets.size(), 2U);
    used.insert(assets.begin(), assets.end());
    EXPECT_EQ(scene->info.name, kPlaySceneTask);
    EXPECT_TRUE(scene->expert.phases.empty()) << "a play scene has no expert";
    EXPECT_TRUE(scene->plan.steps.empty());
    // nothing of a task: no placement rule, no goal marker, and a success that never holds
    EXPECT_TRUE(scene->placements.empty());
    EXPECT_TRUE(scene->goal_site.empty());
    TaskState state;
    state.hand = state.tcp = {0, 0.6, 0.2};
    auto setup = scene->SampleEpisode(seed);
    ASSERT_TRUE(setup.ok()) << setup.status().ToString();
    state.goal = setup->goal;
    EXPECT_FALSE(*scene->IsSuccess(state));
    // the same seed gives the same scene; the fixture's joints start inside their ranges
    auto again = AssemblePlayScene(*library, seed);
    ASSERT_TRUE(again.ok());
    ASSERT_EQ(again->scene.bodies.size(), scene->scene.bodies.size());
    for (size_t b = 0; b < scene->scene.bodies.size(); ++b) {
      const Body& body = scene->scene.bodies[b];
      EXPECT_EQ(body.pose.pos, again->scene.bodies[b].pose.pos) << body.name;
      EXPECT_EQ(body.pose.quat, again->scene.bodies[b].pose.quat) << body.name;
      ASSERT_EQ(body.joints.size(), again->scene.bodies[b].joints.size());
      for (size_t j = 0; j < body.joints.size(); ++j) {
        EXPECT_EQ(body.joints[j].initial, again->scene.bodies[b].joints[j].initial) << body.name << "." << body.joints[j].name;
      }
      for (const Joint& j : body.joints) {
        if (j.type == JointType::kFree || !j.limited) continue;
        EXPECT_GE(j.initial, j.lower) << body.name << "." << j.name;
        EXPECT_LE(j.initial, j.upper) << body.name << "." << j.name;
      }
    }
    // no marker floats where a file put it: the world sites (a task's goal markers) are hidden
    for (const Site& site : scene->scene.sites) {
      if (site.body.empty()) {
        EXPECT_FALSE(site.visible) << "seed " << seed << ": world site " << site.name;
      }
    }
    // compared with the asset as its own file lays it out
    auto plain = LoadTaskText("include = [\"common/arena.toml\", \"" + assets[0] +
                                  "\"]\nname = \"x\"\ngroup = \"x\"\ninstruction = \"x\"\n[goal]\nposition = "
                                  "\"vec(0, 0, 0)\"\n[observation]\nsite = \"s\"\n[[sites]]\nname = \"s\"\n"
                                  "[success]\nthreshold = 0.01\n",
                              kTaskDir + "/x.toml");
    ASSERT_TRUE(plain.ok()) << plain.status().ToString();
    // the fixture's own settings hold: its hand start, not the arena's the object includes again
    EXPECT_EQ(scene->scene.gripper.init_pos, plain->scene.gripper.init_pos) << assets[0];
    if (assets[0] == "common/window.toml") {
      window_seen = true;
      EXPECT_NE(scene->scene.gripper.init_pos, (Vec3{0, 0.6, 0.2})) << "the arena's hand start overrode the window's";
    }
    for (const Body& body : plain->scene.bodies) {
      const auto it = std::find_if(scene->scene.bodies.begin(), scene->scene.bodies.end(),
                                   [&](const Body& b) { return b.name == body.name; });
      ASSERT_NE(it, scene->scene.bodies.end()) << body.name;
      if (body.parent.empty() && it->pose.pos != body.pose.pos) ++fixtures_moved;
      for (size_t j = 0; j < body.joints.size(); ++j) {
        if (body.joints[j].limited && it->joints[j].initial != body.joints[j].initial) ++joints_moved;
      }
    }
  }
  // two seeds differ
  std::vector<std::string> a0, a1;
  auto s0 = AssemblePlayScene(*library, 0, {}, &a0), s1 = AssemblePlayScene(*library, 1, {}, &a1);
  ASSERT_TRUE(s0.ok() && s1.ok());
  bool differ = a0 != a1;
  for (size_t b = 0; !differ && b < s0->scene.bodies.size(); ++b) {
    differ = s0->scene.bodies[b].pose.pos != s1->scene.bodies[b].pose.pos;
  }
  EXPECT_TRUE(differ) << "seeds 0 and 1 assembled the same scene";
  // every asset of the library appears in 60 scenes; fixtures move and their joints open
  EXPECT_EQ(used.size(), library->fixtures.size() + library->objects.size());
  EXPECT_GT(fixtures_moved, 50);
  EXPECT_GT(joints_moved, 30);
  // no scene reads a task file: each is the arena and two assets of common/, none a task's file
  std::set<std::string> task_files;
  for (const std::string& task : suite->TaskNames()) task_files.insert((**suite->Find(task)).source_file);
  for (const std::string& asset : used) {
    EXPECT_EQ(asset.rfind("common/", 0), 0U) << asset;
    EXPECT_EQ(task_files.count(kTaskDir + "/" + asset), 0U) << asset;
  }
  // a window sets its own hand start; in its play scenes it holds
  EXPECT_TRUE(window_seen);
}

// a fixture turned and moved is turned and moved rigidly, jointed parts included: in the scene's
// kinematics (joints at their drawn values) every site of the fixture is where the turn about its
// first top-level body and the shift put it, against the same scene unturned and unshifted
TEST(PlaySceneTest, AFixtureIsTurnedAndMovedRigidlyWithItsOpenedParts) {
  auto library = AssetLibrary::Load(kTaskDir);
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  PlaySceneSettings still;
  still.fixture_shift_x = still.fixture_shift_y = still.fixture_yaw = 0;
  int checked = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    std::vector<std::string> assets;
    auto turned = AssemblePlayScene(*library, seed, {}, &assets);
    auto plain = AssemblePlayScene(*library, seed, still);
    ASSERT_TRUE(turned.ok() && plain.ok());
    const auto fixture = std::find_if(library->fixtures.begin(), library->fixtures.end(),
                                      [&](const auto& a) { return a.file == assets[0]; });
    ASSERT_NE(fixture, library->fixtures.end());
    const std::vector<Pose> a = WorldPoses(turned->scene), b = WorldPoses(plain->scene);
    const int root = FindBody(turned->scene, fixture->root_bodies.front());
    ASSERT_GE(root, 0);
    const Quat turn = Multiply(a[root].quat, Conjugate(b[root].quat));
    EXPECT_NEAR(turn[1], 0, 1e-9) << "the turn is about z only";
    EXPECT_NEAR(turn[2], 0, 1e-9);
    for (const Site& site : turned->scene.sites) {
      if (std::find(fixture->bodies.begin(), fixture->bodies.end(), site.body) == fixture->bodies.end()) continue;
      const int body = FindBody(turned->scene, site.body);
      const Vec3 at_a = Transform(a[body], site.pos), at_b = Transform(b[body], site.pos);
      const Vec3 expected = Add(a[root].pos, Rotate(turn, Sub(at_b, b[root].pos)));
      for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(at_a[k], expected[k], 1e-9) << assets[0] << " " << site.name;
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
}

// a fixture of two top-level bodies (a library of one's own) moves as one: the second keeps its
// distance to the first, turned by the same yaw as both bodies' orientations
TEST(PlaySceneTest, AFixtureOfTwoTopLevelBodiesTurnsAboutTheFirst) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("demogen_play_scene_test_" + std::to_string(::getpid()));
  fs::create_directories(dir / "common");
  fs::copy_file(kTaskDir + "/common/arena.toml", dir / "common/arena.toml", fs::copy_options::overwrite_existing);
  fs::copy_file(kTaskDir + "/common/puck.toml", dir / "common/puck.toml", fs::copy_options::overwrite_existing);
  std::ofstream(dir / "common/twin.toml") << R"toml(include = "arena.toml"
[[bodies]]
name = "left"
pos = [-0.1, 0.9, 0.05]
  [[bodies.geoms]]
  name = "left_box"
  type = "box"
  size = [0.02, 0.02, 0.05]
[[bodies]]
name = "right"
pos = [0.1, 0.9, 0.05]
  [[bodies.geoms]]
  name = "right_box"
  type = "box"
  size = [0.02, 0.02, 0.05]
)toml";
  auto library = AssetLibrary::Load(dir.string());
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  ASSERT_EQ(library->fixtures.size(), 1U);
  EXPECT_EQ(library->fixtures[0].root_bodies, (std::vector<std::string>{"left", "right"}));
  for (uint64_t seed = 0; seed < 10; ++seed) {
    auto scene = AssemblePlayScene(*library, seed);
    ASSERT_TRUE(scene.ok()) << scene.status().ToString();
    const Body& left = scene->scene.bodies[FindBody(scene->scene, "left")];
    const Body& right = scene->scene.bodies[FindBody(scene->scene, "right")];
    const double dx = right.pose.pos[0] - left.pose.pos[0], dy = right.pose.pos[1] - left.pose.pos[1];
    EXPECT_NEAR(std::hypot(dx, dy), 0.2, 1e-12);
    EXPECT_NEAR(right.pose.pos[2], 0.05, 1e-12);
    const double yaw = 2 * std::atan2(left.pose.quat[3], left.pose.quat[0]);
    EXPECT_NEAR(std::atan2(dy, dx), yaw, 1e-9) << "seed " << seed << ": the second body turned the other way";
    EXPECT_GT(std::abs(yaw), 1e-6) << "seed " << seed << ": not turned";
    for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(right.pose.quat[k], left.pose.quat[k], 1e-12);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace demogen::core::tasks
