// The scripted experts on the real MuJoCo backend, loaded through the host's plugin loader:
// a reduced CI check (3 seeded episodes per task, every one must succeed) plus the physics
// facts the experts depend on.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/expert.h"
#include "demogen/core/tasks/knowledge.h"
#include "demogen/core/tasks/plan_derivation.h"
#include "demogen/core/tasks/play_scene.h"
#include "demogen/kinematics.h"
#include "demogen/plan.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/simulator.h"

namespace demogen::core::tasks {
namespace {

const std::string kPlugin = DEMOGEN_PLUGIN_DIR "/libsimulator-mujoco.so";

// the simulator's warnings and errors become test failures
class FailingLogger final : public Logger {
 public:
  void Log(LogLevel level, std::string_view message) override {
    if (level >= LogLevel::kWarn) ADD_FAILURE() << "simulator logged: " << message;
  }
};

class TestHost final : public HostContext {
 public:
  Logger& logger() override { return logger_; }
  std::string run_dir() const override { return ""; }
  std::string cache_dir() const override { return ::testing::TempDir(); }

 private:
  FailingLogger logger_;
};

class ExpertMujocoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto loaded = registry_.LoadLibrary(kPlugin);
    ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
    ASSERT_FALSE(loaded->empty());
    auto sim = CreatePlugin<Simulator>(registry_, *loaded->front(), Config(), std::make_shared<TestHost>());
    ASSERT_TRUE(sim.ok()) << sim.status().ToString();
    sim_ = std::move(*sim);
    auto suite = TaskSuite::Load(DEMOGEN_SOURCE_DIR "/configs/tasks");
    ASSERT_TRUE(suite.ok()) << suite.status().ToString();
    suite_ = std::make_unique<TaskSuite>(std::move(*suite));
  }

  PluginRegistry registry_;
  std::shared_ptr<Simulator> sim_;
  std::unique_ptr<TaskSuite> suite_;
};

TEST_F(ExpertMujocoTest, HandSettlesNearMetaWorldsStart) {
  auto env = TaskEnv::Create(*sim_, **suite_->Find("reach"));
  ASSERT_TRUE(env.ok()) << env.status().ToString();
  auto obs = env->Reset(0);
  ASSERT_TRUE(obs.ok()) << obs.status().ToString();
  // MetaWorld: (0.006, 0.600, 0.194) for mocap (0, 0.6, 0.2); within 1 cm is enough for the experts
  EXPECT_NEAR((*obs)[0], 0.006, 0.01);
  EXPECT_NEAR((*obs)[1], 0.600, 0.01);
  EXPECT_NEAR((*obs)[2], 0.194, 0.01);
  EXPECT_GT((*obs)[3], 0.8) << "the gripper should start open";
}

TEST_F(ExpertMujocoTest, GoalMarkersAndObservationPointsAreWhereTheSpecSaysAtReset) {
  for (const auto& name : suite_->TaskNames()) {
    const TaskDefinition& task = **suite_->Find(name);
    auto env = TaskEnv::Create(*sim_, task);
    ASSERT_TRUE(env.ok()) << env.status().ToString();
    auto obs = env->Reset(7);
    ASSERT_TRUE(obs.ok()) << name << ": " << obs.status().ToString();
    auto readout = sim_->Read();
    ASSERT_TRUE(readout.ok());
    // the goal marker sits on the goal, which is also obs[36:39]
    for (size_t i = 0; i < env->scene().sites.size(); ++i) {
      if (env->scene().sites[i].name != task.goal_site) continue;
      for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(readout->sites[i][k], env->episode().goal[k], 1e-9) << name;
    }
    for (size_t k = 0; k < 3; ++k) EXPECT_EQ((*obs)[36 + k], env->episode().goal[k]) << name;
    // the task does not start solved
    EXPECT_GT(*task.SuccessDistance(env->state()), task.success.threshold) << name << " starts successful";
  }
  // spot checks of reset observation points: the button cap face and the drawer handle
  auto button = TaskEnv::Create(*sim_, **suite_->Find("button-press"));
  auto b = *button->Reset(0);
  Vec3 box = button->episode().variables[0].second;
  EXPECT_NEAR(b[5], box[1] - 0.193, 1e-3);
  EXPECT_NEAR(b[6], box[2], 1e-3);
  auto drawer = TaskEnv::Create(*sim_, **suite_->Find("drawer-open"));
  auto d = *drawer->Reset(0);
  Vec3 dr = drawer->episode().variables[0].second;
  EXPECT_NEAR(d[5], dr[1] - 0.17, 1e-3);
  EXPECT_NEAR(d[6], 0.09, 1e-3);
}

TEST_F(ExpertMujocoTest, EveryExpertSucceedsOnThreeSeeds) {
  auto names = suite_->ResolveSet("all");
  ASSERT_TRUE(names.ok());
  for (const auto& name : *names) {
    auto env = TaskEnv::Create(*sim_, **suite_->Find(name));
    ASSERT_TRUE(env.ok()) << env.status().ToString();
    auto run = RunExpert(*env, 3, /*first_seed=*/100, /*epsilon=*/0, /*stop_at_success=*/true);
    ASSERT_TRUE(run.ok()) << name << ": " << run.status().ToString();
    for (const auto& ep : run->details) {
      EXPECT_TRUE(ep.success) << name << " seed " << ep.seed << ": final distance " << ep.final_distance
                              << " > threshold " << (*suite_->Find(name))->success.threshold;
    }
  }
}


// robot play in scenes with contacts (a drawer, a door, a wall): it ranges over its box, never
// winds the weld up into a jump, stays in the gripper's range, and repeats itself per seed
TEST_F(ExpertMujocoTest, PlayRangesWidelyWithoutJumpsAndRepeatsPerSeed) {
  for (const char* name : {"drawer-open", "door-close", "reach-wall"}) {
    const TaskDefinition& task = **suite_->Find(name);
    auto env = TaskEnv::Create(*sim_, task);
    ASSERT_TRUE(env.ok()) << env.status().ToString();
    auto episode = [&](uint64_t seed, int prefix) {
      PlayController::Settings settings;
      settings.prefix = prefix;
      PlayController play(&task, settings, seed);
      std::vector<std::vector<double>> actions;
      std::vector<Vec3> hands;
      auto obs = env->Reset(seed);
      EXPECT_TRUE(obs.ok()) << obs.status().ToString();
      for (int t = 0; t < 400 && obs.ok(); ++t) {
        hands.push_back({(*obs)[0], (*obs)[1], (*obs)[2]});
        auto action = play.Act(*obs);
        EXPECT_TRUE(action.ok()) << action.status().ToString();
        actions.push_back(*action);
        auto step = env->Step(*action);
        EXPECT_TRUE(step.ok()) << step.status().ToString();
        obs = std::move(step->observation);
      }
      return std::make_pair(actions, hands);
    };
    auto [actions, hands] = episode(3, 0);
    EXPECT_EQ(actions, episode(3, 0).first) << name << ": play is not deterministic per seed";
    EXPECT_NE(actions, episode(4, 0).first) << name << ": two seeds played alike";
    Vec3 lo = hands[0], hi = hands[0];
    double jump = 0;
    for (size_t t = 0; t < hands.size(); ++t) {
      for (size_t i = 0; i < 3; ++i) {
        lo[i] = std::min(lo[i], hands[t][i]);
        hi[i] = std::max(hi[i], hands[t][i]);
        EXPECT_GE(hands[t][i], task.scene.gripper.mocap_low[i] - 0.03) << name << " step " << t;
        EXPECT_LE(hands[t][i], task.scene.gripper.mocap_high[i] + 0.03) << name << " step " << t;
      }
      if (t > 0) {
        double d = 0;
        for (size_t i = 0; i < 3; ++i) d += (hands[t][i] - hands[t - 1][i]) * (hands[t][i] - hands[t - 1][i]);
        jump = std::max(jump, std::sqrt(d));
      }
    }
    for (const auto& a : actions) {
      for (double v : a) {
        EXPECT_GE(v, -1.0);
        EXPECT_LE(v, 1.0);
      }
    }
    EXPECT_LT(jump, 0.03) << name << ": the hand jumped " << jump << " m in one step";
    EXPECT_GT(hi[0] - lo[0], 0.15) << name << ": play stayed within " << hi[0] - lo[0] << " m in x";
    EXPECT_GT(hi[2] - lo[2], 0.10) << name << ": play stayed within " << hi[2] - lo[2] << " m in z";
    // with a prefix, the episode starts with the task's expert: the first action is the expert's
    const Expert expert(task);
    PlayController::Settings settings;
    settings.prefix = 400;
    settings.epsilon = 0;
    bool expert_first = false;
    for (uint64_t seed = 0; seed < 5 && !expert_first; ++seed) {
      PlayController play(&task, settings, seed);
      auto obs = env->Reset(seed);
      ASSERT_TRUE(obs.ok());
      expert_first = *play.Act(*obs) == *expert.Act(*obs);
    }
    EXPECT_TRUE(expert_first) << name << ": no episode of five started with the expert";
  }
}


// robot play in scenes assembled from the asset library: every pair of a fixture and an object
// builds on MuJoCo without a warning; most scenes settle (the object rests where it was put)
// and one that does not (the puck where an open door's leaf stands) is told apart; play moves
// the hand over a settled scene without a jump and never "succeeds"
TEST_F(ExpertMujocoTest, PlayScenesOfEveryAssetPairBuildSettleAndPlay) {
  auto library = AssetLibrary::Load(DEMOGEN_SOURCE_DIR "/configs/tasks");
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  std::set<std::vector<std::string>> seen;
  int drawn = 0, settled = 0;
  for (uint64_t seed = 0; seen.size() < library->pairs.size() && seed < 400; ++seed) {
    auto next = NextSettledPlayScene(*sim_, *library, seed);
    ASSERT_TRUE(next.ok()) << next.status().ToString();
    drawn += static_cast<int>(next->seed - seed) + 1;
    ++settled;
    seed = next->seed;
    if (!seen.insert(next->assets).second) continue;
    const TaskDefinition& scene = next->scene;
    const std::string what = next->assets[0] + " + " + next->assets[1] + " (seed " + std::to_string(seed) + ")";
    auto env = TaskEnv::Create(*sim_, scene);
    ASSERT_TRUE(env.ok()) << what << ": " << env.status().ToString();
    PlayController::Settings settings;
    settings.prefix = 0;
    PlayController play(&scene, settings, seed);
    auto obs = env->Reset(seed);
    ASSERT_TRUE(obs.ok()) << what << ": " << obs.status().ToString();
    Vec3 last{(*obs)[0], (*obs)[1], (*obs)[2]}, lo = last, hi = last;
    for (int t = 0; t < 300; ++t) {
      auto action = play.Act(*obs);
      ASSERT_TRUE(action.ok()) << what << ": " << action.status().ToString();
      auto step = env->Step(*action);
      ASSERT_TRUE(step.ok()) << what << ": " << step.status().ToString();
      EXPECT_FALSE(step->success) << what << ": a play scene has no task to accomplish";
      obs = std::move(step->observation);
      const Vec3 hand{(*obs)[0], (*obs)[1], (*obs)[2]};
      double d = 0;
      for (size_t i = 0; i < 3; ++i) {
        d += (hand[i] - last[i]) * (hand[i] - last[i]);
        lo[i] = std::min(lo[i], hand[i]);
        hi[i] = std::max(hi[i], hand[i]);
      }
      EXPECT_LT(std::sqrt(d), 0.03) << what << ": the hand jumped at step " << t;
      last = hand;
    }
    EXPECT_GT(hi[0] - lo[0], 0.10) << what << ": play stayed within " << hi[0] - lo[0] << " m in x";
  }
  EXPECT_EQ(seen.size(), library->pairs.size()) << "400 seeds did not draw every pair";
  EXPECT_GT(settled, drawn / 2) << settled << " of " << drawn << " scenes settled";
  EXPECT_LT(settled, drawn) << "every scene settled: the check found no overlap";

  // seed 36 puts the puck where an open door's leaf stands: it is thrown, and the check says so
  std::vector<std::string> assets;
  auto thrown = AssemblePlayScene(*library, 36, {}, &assets);
  ASSERT_TRUE(thrown.ok());
  ASSERT_EQ(assets, (std::vector<std::string>{"common/door.toml", "common/puck.toml"}));
  auto env = TaskEnv::Create(*sim_, *thrown);
  ASSERT_TRUE(env.ok());
  const auto puck = std::find_if(library->objects.begin(), library->objects.end(),
                                 [](const auto& a) { return a.file == "common/puck.toml"; });
  const auto door = std::find_if(library->fixtures.begin(), library->fixtures.end(),
                                 [](const auto& a) { return a.file == "common/door.toml"; });
  ASSERT_NE(puck, library->objects.end());
  ASSERT_NE(door, library->fixtures.end());
  auto settles = PlaySceneSettles(*env, *door, *puck, 36);
  ASSERT_TRUE(settles.ok()) << settles.status().ToString();
  EXPECT_FALSE(*settles);
}

// a fixture turned and moved is turned and moved as one rigid thing: every site on its welded
// parts (the simulator's world positions) is where the turn about its first top-level body and
// the shift put it, compared with the same scene unturned and unshifted (the jointed parts, in
// the scene's kinematics: tasks_suite_test)
TEST_F(ExpertMujocoTest, APlaySceneTurnsAndMovesItsFixtureRigidly) {
  auto library = AssetLibrary::Load(DEMOGEN_SOURCE_DIR "/configs/tasks");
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
    auto read = [&](const TaskDefinition& scene) {
      auto env = TaskEnv::Create(*sim_, scene);
      EXPECT_TRUE(env.ok()) << env.status().ToString();
      EXPECT_TRUE(env->Reset(seed).ok());
      return *sim_->Read();
    };
    const Readout a = read(*turned), b = read(*plain);
    // the pivot (the first top-level body) and the turn, from the scenes themselves
    const auto index = [&](const TaskDefinition& scene, const std::string& name) {
      for (size_t i = 0; i < scene.scene.bodies.size(); ++i) {
        if (scene.scene.bodies[i].name == name) return i;
      }
      return scene.scene.bodies.size();
    };
    const size_t root = index(*turned, fixture->root_bodies.front());
    ASSERT_LT(root, turned->scene.bodies.size());
    const Vec3 pivot_a = a.bodies[root].pos, pivot_b = b.bodies[root].pos;
    const Quat turn = Multiply(a.bodies[root].quat, Conjugate(b.bodies[root].quat));
    EXPECT_NEAR(turn[1], 0, 1e-6) << "the turn is about z only";
    EXPECT_NEAR(turn[2], 0, 1e-6);
    // a body welded to the table through its whole chain cannot have moved while the hand settled
    auto welded = [&](std::string body) {
      while (!body.empty()) {
        const size_t i = index(*turned, body);
        if (i >= turned->scene.bodies.size() || !turned->scene.bodies[i].joints.empty()) return false;
        body = turned->scene.bodies[i].parent;
      }
      return true;
    };
    for (size_t i = 0; i < turned->scene.sites.size(); ++i) {
      const Site& site = turned->scene.sites[i];
      if (std::find(fixture->bodies.begin(), fixture->bodies.end(), site.body) == fixture->bodies.end()) continue;
      if (!welded(site.body)) continue;
      const Vec3 rel{b.sites[i][0] - pivot_b[0], b.sites[i][1] - pivot_b[1], b.sites[i][2] - pivot_b[2]};
      const Vec3 r = Rotate(turn, rel);
      for (size_t k = 0; k < 3; ++k) {
        EXPECT_NEAR(a.sites[i][k], pivot_a[k] + r[k], 1e-3) << assets[0] << " site " << site.name << " axis " << k;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 5) << "too few fixture sites compared";
}

// ---- few-shot plans derived from the experts ----------------------------------------------

TEST_F(ExpertMujocoTest, ADerivedPlanFollowsTheExpertOntoTheManipulatedBody) {
  const TaskDefinition& task = **suite_->Find("drawer-open");
  auto env = TaskEnv::Create(*sim_, task);
  ASSERT_TRUE(env.ok()) << env.status().ToString();
  auto plan = DeriveExamplePlan(*env, 0);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_THAT(plan->rationale, ::testing::HasSubstr("manipulating 'drawer_link'"));
  ASSERT_GE(plan->steps.size(), 3u);
  const Scene scene = ApplyLayout(task.BuildScene(), *task.SampleLayout(0));
  bool contact = false;
  for (const PlanStep& s : plan->steps) {
    ASSERT_NE(FindPlanPrimitive(s.primitive), nullptr) << s.primitive;
    EXPECT_TRUE(FindSite(scene, s.entity) >= 0 || FindBody(scene, s.entity) >= 0) << s.entity;
    EXPECT_GT(s.max_steps, 0);
    EXPECT_GE(s.tolerance, 0.01);
    contact = contact || s.primitive == "push";
  }
  EXPECT_TRUE(contact) << "the drawer moved, so some step moves it";
  EXPECT_EQ(plan->steps.front().primitive, "move") << "the hand first goes to the handle through free space";
  // the same run gives the same plan
  auto again = DeriveExamplePlan(*env, 0);
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->steps.size(), plan->steps.size());
  for (size_t i = 0; i < plan->steps.size(); ++i) {
    for (size_t k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(again->steps[i].offset[k], plan->steps[i].offset[k]);
  }
}

TEST_F(ExpertMujocoTest, AReachDerivesPlansRelativeToTheGoalMarkerAndAGraspHoldsTheFingers) {
  auto reach_env = TaskEnv::Create(*sim_, **suite_->Find("reach"));
  ASSERT_TRUE(reach_env.ok());
  auto reach = DeriveExamplePlan(*reach_env, 0);
  ASSERT_TRUE(reach.ok()) << reach.status().ToString();
  EXPECT_THAT(reach->rationale, ::testing::HasSubstr("nothing manipulated"));
  for (const PlanStep& s : reach->steps) EXPECT_EQ(s.entity, "goal");
  // the expert reaches within 5 cm and then settles: the last target is the goal itself
  EXPECT_LT(Norm(reach->steps.back().offset), 0.02);

  auto push_env = TaskEnv::Create(*sim_, **suite_->Find("push"));
  ASSERT_TRUE(push_env.ok());
  auto push = DeriveExamplePlan(*push_env, 0);
  ASSERT_TRUE(push.ok()) << push.status().ToString();
  auto grip = std::find_if(push->steps.begin(), push->steps.end(), [](const PlanStep& s) { return s.primitive == "grip"; });
  ASSERT_NE(grip, push->steps.end()) << "the push expert grasps the puck";
  EXPECT_EQ(grip->gripper, 1);
  // the fingers close after the hand came down open, and the puck then goes to the goal marker
  ASSERT_NE(grip, push->steps.begin());
  EXPECT_LT((grip - 1)->gripper, 0);
  EXPECT_EQ(push->steps.back().primitive, "slide");
  EXPECT_EQ(push->steps.back().entity, "goal");
}

TEST_F(ExpertMujocoTest, ADerivedPlanEndsWhereTheTaskIsDoneAndChangesTheFingersOnTheWay) {
  // door-lock's expert pushes the lock down past the edge of success, then lifts the hand away
  auto lock_env = TaskEnv::Create(*sim_, **suite_->Find("door-lock"));
  ASSERT_TRUE(lock_env.ok());
  DerivationSettings keep;
  keep.trim_after_success = false;
  auto untrimmed = DeriveExamplePlan(*lock_env, 0, keep);
  ASSERT_TRUE(untrimmed.ok()) << untrimmed.status().ToString();
  ASSERT_EQ(untrimmed->steps.back().primitive, "move") << "the expert's retreat, the premise of this test";
  auto trimmed = DeriveExamplePlan(*lock_env, 0);
  ASSERT_TRUE(trimmed.ok()) << trimmed.status().ToString();
  EXPECT_EQ(trimmed->steps.back().primitive, "push") << "the push that settles the lock stays, the retreat goes";
  EXPECT_LT(trimmed->steps.size(), untrimmed->steps.size());

  // window-open's expert closes its fingers in free space on the way to the handle
  auto window_env = TaskEnv::Create(*sim_, **suite_->Find("window-open"));
  ASSERT_TRUE(window_env.ok());
  auto holds_before_contact = [](const MotionPlan& plan) {
    int holds = 0;
    for (const PlanStep& s : plan.steps) {
      if (s.primitive == "push") break;
      holds += s.primitive == "grip" || s.primitive == "release";
    }
    return holds;
  };
  auto first_push = [](const MotionPlan& plan) {
    return std::find_if(plan.steps.begin(), plan.steps.end(), [](const PlanStep& s) { return s.primitive == "push"; });
  };
  DerivationSettings stop;
  stop.fingers_on_the_way = false;
  auto stopping = DeriveExamplePlan(*window_env, 0, stop);
  ASSERT_TRUE(stopping.ok()) << stopping.status().ToString();
  ASSERT_GT(holds_before_contact(*stopping), 0) << "a hand that stops to close its fingers, the premise of this test";
  auto moving = DeriveExamplePlan(*window_env, 0);
  ASSERT_TRUE(moving.ok()) << moving.status().ToString();
  EXPECT_EQ(holds_before_contact(*moving), 0);
  ASSERT_NE(first_push(*moving), moving->steps.end());
  EXPECT_GT(first_push(*moving)->gripper, 0) << "the fingers are closed by the time the hand pushes";
}

TEST_F(ExpertMujocoTest, AnObjectDraggedToAPointTheExpertFixesWhateverTheGoalIsDraggedToThatPointOfTheWorld) {
  // plate-slide-back's expert drags the plate out of its cabinet toward (0.15, 0.55) until the
  // hand is past y = 0.6, whatever the goal, then sweeps it along -x through the goal
  TaskDefinition task = **suite_->Find("plate-slide-back");
  ASSERT_GE(task.expert.phases.size(), 5u);
  auto env = TaskEnv::Create(*sim_, task);
  ASSERT_TRUE(env.ok()) << env.status().ToString();
  auto first_push = [](const MotionPlan& plan) {
    return std::find_if(plan.steps.begin(), plan.steps.end(), [](const PlanStep& s) { return s.primitive == "push"; });
  };
  auto plan = DeriveExamplePlan(*env, 0);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  auto drag = first_push(*plan);
  ASSERT_NE(drag, plan->steps.end());
  EXPECT_EQ(drag->entity, "") << "a point of the world";
  EXPECT_NEAR(drag->offset[1], 0.6, 0.01) << "where the expert's phase ended";
  EXPECT_GT(drag->offset[0], 0.05) << "on the way to x = 0.15";
  // the sweep aims 10 cm ahead of the hand (a direction, not a place) and ends at success: at
  // the goal marker
  EXPECT_EQ(plan->steps.back().entity, "goal");

  // the same drag toward a point that moves with the goal: relative to the goal marker
  auto follows = Expression::Parse("vec(goal.x + 0.15, 0.55, hand.z)");
  ASSERT_TRUE(follows.ok());
  task.expert.phases[3].target = *follows;
  auto goal_env = TaskEnv::Create(*sim_, task);
  ASSERT_TRUE(goal_env.ok());
  auto goal_plan = DeriveExamplePlan(*goal_env, 0);
  ASSERT_TRUE(goal_plan.ok()) << goal_plan.status().ToString();
  ASSERT_NE(first_push(*goal_plan), goal_plan->steps.end());
  EXPECT_EQ(first_push(*goal_plan)->entity, "goal");

  // a phase's aim can be asked for whether or not its test holds, and only for its phases
  Expert expert(task);
  std::vector<double> obs(ObservationLayout::kSize, 0.0);
  obs[ObservationLayout::kGoal] = 0.05;
  auto aim = expert.Target(obs, 3);
  ASSERT_TRUE(aim.ok()) << aim.status().ToString();
  EXPECT_NEAR((*aim)[0], 0.2, 1e-9);
  EXPECT_EQ(expert.Target(obs, 9).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(ExpertMujocoTest, AnExpertThatFailsAtTheExampleLayoutDerivesNoPlan) {
  TaskDefinition task = **suite_->Find("drawer-open");
  task.expert.phases.resize(1);
  task.expert.phases[0].when = Expression();
  auto idle = Expression::Parse("hand");
  ASSERT_TRUE(idle.ok());
  task.expert.phases[0].target = *idle;
  auto env = TaskEnv::Create(*sim_, task);
  ASSERT_TRUE(env.ok());
  auto plan = DeriveExamplePlan(*env, 0);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), ::testing::HasSubstr("'drawer-open'"));
  EXPECT_THAT(plan.status().message(), ::testing::HasSubstr("does not accomplish it"));
}

TEST_F(ExpertMujocoTest, TheKnowledgeOfAFoldCarriesPlansDerivedNotWritten) {
  auto derived = BuildPlanningKnowledge(*suite_, {"fold1"}, 0, sim_.get());
  ASSERT_TRUE(derived.ok()) << derived.status().ToString();
  auto written = BuildPlanningKnowledge(*suite_, {"fold1"}, 0);
  ASSERT_TRUE(written.ok());
  ASSERT_EQ(derived->examples.size(), written->examples.size());
  for (const PlanExample& e : derived->examples) {
    EXPECT_THAT(e.plan.rationale, ::testing::HasSubstr("derived from the scripted expert of '" + e.task.name + "'"));
    EXPECT_FALSE(e.plan.steps.empty()) << e.task.name;
  }
}

}  // namespace
}  // namespace demogen::core::tasks
