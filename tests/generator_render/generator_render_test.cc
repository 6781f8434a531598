// generator-render through the real host: simulator-mujoco builds shipped task scenes, the
// generator executes hand-written plans in it, and frames, metadata and errors are checked.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "demogen/camera_model.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/task_env.h"
#include "test_fixture.h"

namespace demogen::generator_render {
namespace testing {

// the libraries are loaded once per process, as the host does (libraries never unload)
core::PluginRegistry& Registry() {
  static auto* registry = new core::PluginRegistry;
  return *registry;
}

const core::PluginInfo& Load(const std::string& path) {
  auto infos = Registry().LoadLibrary(path);
  if (!infos.ok() || infos->size() != 1) {
    std::fprintf(stderr, "cannot load %s: %s\n", path.c_str(), infos.status().ToString().c_str());
    std::abort();
  }
  return *infos->front();
}

const core::tasks::TaskSuite& Suite() {
  static const auto* suite = [] {
    auto loaded = core::tasks::TaskSuite::Load(DEMOGEN_SOURCE_DIR "/configs/tasks");
    if (!loaded.ok()) {
      std::fprintf(stderr, "cannot load the task suite: %s\n", loaded.status().ToString().c_str());
      std::abort();
    }
    return new core::tasks::TaskSuite(std::move(*loaded));
  }();
  return *suite;
}

std::shared_ptr<VideoGenerator> MakeGenerator(const std::string& config_toml) {
  static const core::PluginInfo& info = Load(DEMOGEN_PLUGIN_DIR "/libgenerator-render.so");
  auto config = Config::Parse(config_toml);
  EXPECT_TRUE(config.ok()) << config.status().ToString();
  if (!config.ok()) return nullptr;
  auto made = core::CreatePlugin<VideoGenerator>(Registry(), info, *config,
                                                 std::make_shared<core::PluginHost>("t", "", ""));
  EXPECT_TRUE(made.ok()) << made.status().ToString();
  return made.ok() ? *made : nullptr;
}

std::shared_ptr<Simulator> MakeSimulator() {
  static const core::PluginInfo& info = Load(DEMOGEN_PLUGIN_DIR "/libsimulator-mujoco.so");
  auto made = core::CreatePlugin<Simulator>(Registry(), info, Config(),
                                            std::make_shared<core::PluginHost>("t", "", ""));
  EXPECT_TRUE(made.ok()) << made.status().ToString();
  return made.ok() ? *made : nullptr;
}

int JointIndex(const Scene& scene, const std::string& name) {
  int index = 0;
  for (const Body& body : scene.bodies) {
    for (const Joint& joint : body.joints) {
      if (joint.name == name) return index;
      index += joint.type == JointType::kFree ? 7 : 1;
    }
  }
  return -1;
}

GenerateRequest RequestFor(const std::string& task_name, uint64_t seed, Simulator* sim, const MotionPlan& plan) {
  GenerateRequest request;
  auto task = Suite().Find(task_name);
  EXPECT_TRUE(task.ok()) << task.status().ToString();
  if (!task.ok()) return request;
  request.scene = (*task)->BuildScene();
  auto layout = (*task)->SampleLayout(seed);
  EXPECT_TRUE(layout.ok()) << layout.status().ToString();
  if (layout.ok()) request.layout = *layout;
  request.plan = plan;
  request.seed = seed;
  request.camera.width = 64;
  request.camera.height = 48;
  request.simulator = sim;
  if (sim != nullptr) {
    Status built = sim->Build(request.scene);
    EXPECT_TRUE(built.ok()) << built.ToString();
  }
  return request;
}

}  // namespace testing

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::JointIndex;
using testing::MakeGenerator;
using testing::MakeSimulator;
using testing::RequestFor;
using testing::Suite;
using nlohmann::json;

PlanStep Step(const std::string& primitive, const std::string& entity, Vec3 offset, double gripper, double gain,
              double tolerance, int max_steps) {
  PlanStep s;
  s.primitive = primitive;
  s.entity = entity;
  s.offset = offset;
  s.gripper = gripper;
  s.gain = gain;
  s.tolerance = tolerance;
  s.max_steps = max_steps;
  return s;
}

// reach: go to a point 3 cm in front of and 2 cm above the goal marker
MotionPlan ReachPlan() {
  MotionPlan plan;
  plan.task = "reach";
  plan.steps = {Step("move", "goal", {0, -0.03, 0.02}, -1, 10, 0.01, 150)};
  return plan;
}

// drawer-open: above the handle, down in front of it, then pull along -y (the slide axis)
MotionPlan DrawerOpenPlan() {
  MotionPlan plan;
  plan.task = "drawer-open";
  plan.steps = {Step("move", "drawer_open_point", {0, 0, 0.28}, -1, 10, 0.02, 150),
                Step("descend", "drawer_open_point", {0, 0, -0.02}, -1, 10, 0.02, 100),
                Step("pull", "drawer_open_point", {0, -0.1, -0.02}, -1, 10, 0.01, 100)};
  return plan;
}

Vec3 SiteOf(const Scene& scene, const Readout& r, const std::string& name) {
  for (size_t i = 0; i < scene.sites.size(); ++i) {
    if (scene.sites[i].name == name) return r.sites[i];
  }
  ADD_FAILURE() << "no site " << name;
  return {0, 0, 0};
}

double Distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

json Meta(const GeneratedDemo& demo) {
  json meta = json::parse(demo.metadata_json, nullptr, false);
  EXPECT_FALSE(meta.is_discarded()) << demo.metadata_json;
  return meta;
}

TEST(GeneratorRenderTest, ReachPlanEndsNearTheGoalWithFullRateAndSampledFrames) {
  auto gen = MakeGenerator();
  auto sim = MakeSimulator();
  ASSERT_TRUE(gen && sim);
  GenerateRequest request = RequestFor("reach", 1, sim.get(), ReachPlan());
  auto demo = gen->Generate(request);
  ASSERT_TRUE(demo.ok()) << demo.status().ToString();

  // the hand ended at the goal + offset (the goal marker does not move)
  auto after = sim->Read();
  ASSERT_TRUE(after.ok());
  Vec3 goal = SiteOf(request.scene, *after, "goal");
  Vec3 aim = {goal[0], goal[1] - 0.03, goal[2] + 0.02};
  EXPECT_LT(Distance(after->hand, aim), 0.015) << "hand " << after->hand[0] << ", " << after->hand[1] << ", "
                                                << after->hand[2];

  // full rate: a frame after reset and after each control step, all of the camera's size
  json meta = Meta(*demo);
  int executed = meta["executed_steps"];
  EXPECT_GT(executed, 10);
  EXPECT_EQ(meta["plan_steps"][0]["status"], "completed");
  EXPECT_EQ(meta["plan_steps"][0]["control_steps"], executed);
  EXPECT_EQ(meta["plugin"], "generator-render");
  EXPECT_FALSE(meta["budget_exhausted"].get<bool>());
  ASSERT_EQ(demo->video.frames.size(), static_cast<size_t>(executed + 1));
  EXPECT_DOUBLE_EQ(demo->video.fps, 80.0);
  for (const Image& f : demo->video.frames) {
    ASSERT_EQ(f.width, 64);
    ASSERT_EQ(f.height, 48);
    ASSERT_EQ(f.pixels.size(), 64u * 48u * 3u);
  }
  ASSERT_EQ(demo->pose_video.frames.size(), demo->video.frames.size());
  EXPECT_EQ(demo->pose_video.frames[0].width, 64);
  EXPECT_EQ(demo->pose_video.frames[0].height, 48);

  // the sampled clip: every 3rd control step from 0, at most 36 frames
  std::vector<int> sampled = meta["sampled_frames"];
  size_t expected = std::min<size_t>(36, executed / 3 + 1);
  ASSERT_EQ(sampled.size(), expected);
  for (size_t i = 0; i < sampled.size(); ++i) EXPECT_EQ(sampled[i], static_cast<int>(3 * i));
  EXPECT_NEAR(meta["sampled_fps"].get<double>(), 80.0 / 3, 1e-9);

  // the hand moves across the frames: first and last frame differ
  EXPECT_NE(demo->video.frames.front().pixels, demo->video.frames.back().pixels);
}

TEST(GeneratorRenderTest, SampledOnlyModeReturnsTheClipAtTheSampledRate) {
  auto gen = MakeGenerator("full_rate = false");
  auto sim = MakeSimulator();
  ASSERT_TRUE(gen && sim);
  GenerateRequest request = RequestFor("reach", 1, sim.get(), ReachPlan());
  request.max_frames = 5;
  request.frame_skip = 4;
  auto demo = gen->Generate(request);
  ASSERT_TRUE(demo.ok()) << demo.status().ToString();
  json meta = Meta(*demo);
  int executed = meta["executed_steps"];
  ASSERT_GE(executed, 16) << "the plan is long enough to fill the clip";
  ASSERT_EQ(demo->video.frames.size(), 5u);
  ASSERT_EQ(demo->pose_video.frames.size(), 5u);
  EXPECT_DOUBLE_EQ(demo->video.fps, 20.0);
  EXPECT_EQ(meta["sampled_frames"], json({0, 1, 2, 3, 4}));
  EXPECT_EQ(meta["sampled_control_steps"], json({0, 4, 8, 12, 16}));
}

TEST(GeneratorRenderTest, DrawerOpenPlanMovesTheDrawerJoint) {
  auto gen = MakeGenerator("full_rate = false");
  auto sim = MakeSimulator();
  ASSERT_TRUE(gen && sim);
  GenerateRequest request = RequestFor("drawer-open", 2, sim.get(), DrawerOpenPlan());
  int joint = JointIndex(request.scene, "goal_slidey");
  ASSERT_GE(joint, 0);
  ASSERT_TRUE(sim->Reset(request.layout).ok());
  auto before = sim->Read();
  ASSERT_TRUE(before.ok());

  auto demo = gen->Generate(request);
  ASSERT_TRUE(demo.ok()) << demo.status().ToString();
  auto after = sim->Read();
  ASSERT_TRUE(after.ok());
  // negative q pulls the drawer out
  EXPECT_LT(after->joints[joint], before->joints[joint] - 0.03)
      << "drawer joint " << before->joints[joint] << " -> " << after->joints[joint] << "; " << demo->metadata_json;
  json meta = Meta(*demo);
  EXPECT_EQ(meta["plan_steps"].size(), 3u);
  EXPECT_EQ(meta["plan_steps"][2]["primitive"], "pull");
}

TEST(GeneratorRenderTest, SameRequestTwiceGivesIdenticalOutput) {
  auto gen = MakeGenerator();
  auto sim = MakeSimulator();
  ASSERT_TRUE(gen && sim);
  MotionPlan plan = ReachPlan();
  plan.steps[0].max_steps = 30;
  GenerateRequest request = RequestFor("reach", 4, sim.get(), plan);
  auto a = gen->Generate(request);
  auto b = gen->Generate(request);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->video.frames.size(), b->video.frames.size());
  for (size_t i = 0; i < a->video.frames.size(); ++i) {
    ASSERT_EQ(a->video.frames[i].pixels, b->video.frames[i].pixels) << "frame " << i;
    ASSERT_EQ(a->pose_video.frames[i].pixels, b->pose_video.frames[i].pixels) << "pose frame " << i;
  }
  EXPECT_EQ(a->metadata_json, b->metadata_json);
}

TEST(GeneratorRenderTest, WithoutTheOracleFlagNoActionInformationIsOutput) {
  auto gen = MakeGenerator();
  auto sim = MakeSimulator();
  ASSERT_TRUE(gen && sim);
  GenerateRequest request = RequestFor("reach", 1, sim.get(), ReachPlan());
  auto demo = gen->Generate(request);
  ASSERT_TRUE(demo.ok()) << demo.status().ToString();
  EXPECT_THAT(demo->metadata_json, Not(HasSubstr("oracle_actions")));
  EXPECT_THAT(demo->metadata_json, Not(HasSubstr("action")));
  // no array of four-number rows anywhere
  json meta = Meta(*demo);
  for (const auto& [key, value] : meta.items()) {
    if (value.is_array() && !value.empty() && value.front().is_array()) ADD_FAILURE() << key << " holds rows";
  }
}

TEST(GeneratorRenderTest, OracleFlagRecordsOneActionPerExecutedStepThatReplays) {
  auto gen = MakeGenerator("record_oracle_actions = true");
  auto sim = MakeSimulator();
  ASSERT_TRUE(gen && sim);
  GenerateRequest request = RequestFor("reach", 1, sim.get(), ReachPlan());
  auto demo = gen->Generate(request);
  ASSERT_TRUE(demo.ok()) << demo.status().ToString();
  json meta = Meta(*demo);
  ASSERT_TRUE(meta.contains("oracle_actions"));
  const json& actions = meta["oracle_actions"];
  ASSERT_EQ(actions.size(), meta["executed_steps"].get<size_t>());
  for (const auto& a : actions) {
    ASSERT_EQ(a.size(), 4u);
    for (double v : a) EXPECT_LE(std::abs(v), 1.0);
  }
  auto final_hand = sim->Read()->hand;

  // the recorded actions, replayed through the task environment, end at the same hand
  auto task = Suite().Find("reach");
  ASSERT_TRUE(task.ok());
  auto env = core::tasks::TaskEnv::Create(*sim, **task);
  ASSERT_TRUE(env.ok()) << env.status().ToString();
  ASSERT_TRUE(env->Reset(1).ok());
  for (const auto& a : actions) ASSERT_TRUE(env->Step(a.get<std::vector<double>>()).ok());
  EXPECT_EQ(sim->Read()->hand, final_hand);
}

TEST(GeneratorRenderTest, EpsilonNoiseReplacesSomeActionsAndTheControllerStillEndsAtTheGoal) {
  auto clean = MakeGenerator("record_oracle_actions = true");
  auto noisy = MakeGenerator("record_oracle_actions = true\nepsilon = 0.3");
  auto sim = MakeSimulator();
  ASSERT_TRUE(clean && noisy && sim);
  GenerateRequest request = RequestFor("reach", 1, sim.get(), ReachPlan());
  auto a = clean->Generate(request);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto b = noisy->Generate(request);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  const Vec3 final_hand = sim->Read()->hand;
  json meta_a = Meta(*a), meta_b = Meta(*b);
  EXPECT_EQ(meta_a["noisy_steps"], 0);
  const int executed = meta_b["executed_steps"], drawn = meta_b["noisy_steps"];
  EXPECT_GT(drawn, 0);
  EXPECT_LT(drawn, executed);
  EXPECT_DOUBLE_EQ(meta_b["epsilon"].get<double>(), 0.3);
  EXPECT_EQ(meta_b["plan_steps"][0]["status"], "completed") << "the tracking controller corrects the random steps";

  // a drawn step moves the fingers too (the tracking action holds the plan's -1); every action in range
  int finger_draws = 0;
  for (const auto& act : meta_b["oracle_actions"]) {
    for (double v : act) EXPECT_LE(std::abs(v), 1.0);
    finger_draws += act[3].get<double>() != -1.0;
  }
  EXPECT_EQ(finger_draws, drawn);
  EXPECT_NE(meta_a["oracle_actions"], meta_b["oracle_actions"]);

  // the noisy actions replay to the same hand; the same request draws the same noise
  auto task = Suite().Find("reach");
  ASSERT_TRUE(task.ok());
  auto env = core::tasks::TaskEnv::Create(*sim, **task);
  ASSERT_TRUE(env.ok()) << env.status().ToString();
  ASSERT_TRUE(env->Reset(1).ok());
  for (const auto& act : meta_b["oracle_actions"]) ASSERT_TRUE(env->Step(act.get<std::vector<double>>()).ok());
  EXPECT_EQ(sim->Read()->hand, final_hand);
  auto again = noisy->Generate(request);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->metadata_json, b->metadata_json);
}

TEST(GeneratorRenderTest, StepBudgetCutsTheRunAndIsReported) {
  auto gen = MakeGenerator("step_budget = 10");
  auto sim = MakeSimulator();
  ASSERT_TRUE(gen && sim);
  MotionPlan plan = ReachPlan();
  plan.steps.push_back(Step("release", "", {0, 0, 0}, -1, 10, 0.01, 5));
  GenerateRequest request = RequestFor("reach", 1, sim.get(), plan);
  auto demo = gen->Generate(request);
  ASSERT_TRUE(demo.ok()) << demo.status().ToString();
  json meta = Meta(*demo);
  EXPECT_EQ(meta["executed_steps"], 10);
  EXPECT_TRUE(meta["budget_exhausted"].get<bool>());
  EXPECT_EQ(meta["plan_steps"][0]["status"], "cut");
  EXPECT_EQ(meta["plan_steps"][1]["status"], "not_run");
  EXPECT_EQ(demo->video.frames.size(), 11u);
}

TEST(GeneratorRenderTest, AStepWhoseHandStopsMovingEndsStalledWhenStallStepsIsOn) {
  auto off = MakeGenerator("record_oracle_actions = true");
  auto on = MakeGenerator("record_oracle_actions = true\nstall_steps = 10\nstall_cm = 0.5");
  auto sim = MakeSimulator();
  ASSERT_TRUE(off && on && sim);
  // a target 30 cm under the goal marker, below the table and the mocap's range: the hand gets
  // there as far as it can and stops; then a reach the hand can finish
  MotionPlan plan;
  plan.task = "reach";
  plan.steps = {Step("descend", "goal", {0, 0, -0.3}, -1, 10, 0.01, 200), ReachPlan().steps[0]};
  GenerateRequest request = RequestFor("reach", 1, sim.get(), plan);
  auto a = off->Generate(request);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto b = on->Generate(request);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  json meta_a = Meta(*a), meta_b = Meta(*b);
  EXPECT_EQ(meta_a["plan_steps"][0]["status"], "timed_out");
  EXPECT_EQ(meta_a["plan_steps"][0]["control_steps"], 200);
  EXPECT_EQ(meta_a["stalled_plan_steps"], 0);
  EXPECT_EQ(meta_b["plan_steps"][0]["status"], "stalled");
  const int stalled_after = meta_b["plan_steps"][0]["control_steps"];
  ASSERT_GT(stalled_after, 10) << "the hand moves for the first steps of the plunge";
  EXPECT_LT(stalled_after, 100) << "the hand stops within a few dozen steps of a 30 cm plunge";
  EXPECT_EQ(meta_b["stalled_plan_steps"], 1);
  EXPECT_EQ(meta_b["stall_steps"], 10);
  // the last 10 steps of the stalled step moved the hand less than 0.5 cm, the 10 before more
  const auto& hands = meta_b["oracle_hand"];
  auto hand = [&](int frame) { return Vec3{hands[frame][0], hands[frame][1], hands[frame][2]}; };
  EXPECT_LT(Distance(hand(stalled_after), hand(stalled_after - 10)), 0.005);
  EXPECT_GE(Distance(hand(stalled_after - 1), hand(stalled_after - 11)), 0.005) << "it ends at the first such step";
  // the next step runs as it would have: both demos end with the reach completed
  EXPECT_EQ(meta_a["plan_steps"][1]["status"], "completed");
  EXPECT_EQ(meta_b["plan_steps"][1]["status"], "completed");
  EXPECT_LT(meta_b["executed_steps"].get<int>(), meta_a["executed_steps"].get<int>() - 100);
  // a step that keeps moving is never stalled: the reach alone takes the same steps either way
  GenerateRequest reach = RequestFor("reach", 1, sim.get(), ReachPlan());
  auto c = off->Generate(reach);
  auto d = on->Generate(reach);
  ASSERT_TRUE(c.ok() && d.ok());
  EXPECT_EQ(Meta(*c)["executed_steps"], Meta(*d)["executed_steps"]);
  EXPECT_EQ(Meta(*d)["plan_steps"][0]["status"], "completed");
}

TEST(GeneratorRenderTest, GripHoldsPositionAndClosesForItsSteps) {
  auto gen = MakeGenerator();
  auto sim = MakeSimulator();
  ASSERT_TRUE(gen && sim);
  MotionPlan plan;
  plan.task = "reach";
  plan.steps = {Step("grip", "goal", {0, 0, 0}, 1, 10, 0.01, 25)};
  GenerateRequest request = RequestFor("reach", 1, sim.get(), plan);
  ASSERT_TRUE(sim->Reset(request.layout).ok());
  auto before = sim->Read();
  auto demo = gen->Generate(request);
  ASSERT_TRUE(demo.ok()) << demo.status().ToString();
  auto after = sim->Read();
  json meta = Meta(*demo);
  EXPECT_EQ(meta["executed_steps"], 25);
  EXPECT_EQ(meta["plan_steps"][0]["status"], "completed");
  EXPECT_LT(Distance(before->hand, after->hand), 0.01) << "a hold step must not travel";
  // the fingers closed: the tips came closer together
  EXPECT_LT(Distance(after->right_tip, after->left_tip), Distance(before->right_tip, before->left_tip) - 0.005);
}

TEST(GeneratorRenderTest, BadRequestsAreInvalidArgumentWithClearMessages) {
  auto gen = MakeGenerator();
  auto sim = MakeSimulator();
  ASSERT_TRUE(gen && sim);
  GenerateRequest good = RequestFor("reach", 1, sim.get(), ReachPlan());

  GenerateRequest unknown_entity = good;
  unknown_entity.plan.steps[0].entity = "no_such_thing";
  auto r1 = gen->Generate(unknown_entity);
  ASSERT_FALSE(r1.ok());
  EXPECT_EQ(r1.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(r1.status().message(), HasSubstr("\"no_such_thing\""));
  EXPECT_THAT(r1.status().message(), HasSubstr("goal"));     // a site it lists
  EXPECT_THAT(r1.status().message(), HasSubstr("obj"));      // a body it lists

  GenerateRequest unknown_primitive = good;
  unknown_primitive.plan.steps[0].primitive = "teleport";
  auto r2 = gen->Generate(unknown_primitive);
  ASSERT_FALSE(r2.ok());
  EXPECT_EQ(r2.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(r2.status().message(), HasSubstr("\"teleport\""));
  EXPECT_THAT(r2.status().message(), HasSubstr("move, descend, grip, release, push, pull, press, rotate, slide"));

  GenerateRequest nan_offset = good;
  nan_offset.plan.steps[0].offset[1] = std::nan("");
  auto r3 = gen->Generate(nan_offset);
  ASSERT_FALSE(r3.ok());
  EXPECT_EQ(r3.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(r3.status().message(), HasSubstr("non-finite"));
  EXPECT_THAT(r3.status().message(), HasSubstr("plan step 0"));

  GenerateRequest no_sim = good;
  no_sim.simulator = nullptr;
  auto r4 = gen->Generate(no_sim);
  ASSERT_FALSE(r4.ok());
  EXPECT_EQ(r4.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(r4.status().message(), HasSubstr("request.simulator is null"));

  GenerateRequest empty = good;
  empty.plan.steps.clear();
  auto r5 = gen->Generate(empty);
  ASSERT_FALSE(r5.ok());
  EXPECT_EQ(r5.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(r5.status().message(), HasSubstr("no steps"));
}

TEST(GeneratorRenderTest, PoseFramesAreBlackExceptNearTheProjectedGripper) {
  auto gen = MakeGenerator();
  auto sim = MakeSimulator();
  ASSERT_TRUE(gen && sim);
  GenerateRequest request = RequestFor("reach", 1, sim.get(), ReachPlan());
  request.camera.width = 128;
  request.camera.height = 96;
  ASSERT_TRUE(sim->Reset(request.layout).ok());
  auto start = sim->Read();
  ASSERT_TRUE(start.ok());
  auto demo = gen->Generate(request);
  ASSERT_TRUE(demo.ok()) << demo.status().ToString();
  auto end = sim->Read();
  ASSERT_TRUE(end.ok());

  // the first and last pose frames against the readouts they were drawn from
  const CameraModel camera(request.camera);
  for (auto [frame, r] : {std::pair{&demo->pose_video.frames.front(), *start},
                          std::pair{&demo->pose_video.frames.back(), *end}}) {
    double lo_u = 1e9, hi_u = -1e9, lo_v = 1e9, hi_v = -1e9;
    for (const Vec3& p : {r.hand, r.right_tip, r.left_tip}) {
      Projection q = camera.Project(p);
      ASSERT_TRUE(q.in_front);
      lo_u = std::min(lo_u, q.u), hi_u = std::max(hi_u, q.u);
      lo_v = std::min(lo_v, q.v), hi_v = std::max(hi_v, q.v);
    }
    const double margin = 8;  // the drawn radii at this depth are a few pixels
    int lit = 0, outside = 0;
    for (int y = 0; y < frame->height; ++y) {
      for (int x = 0; x < frame->width; ++x) {
        bool on = frame->at(x, y, 0) || frame->at(x, y, 1) || frame->at(x, y, 2);
        if (!on) continue;
        ++lit;
        if (x + 0.5 < lo_u - margin || x + 0.5 > hi_u + margin || y + 0.5 < lo_v - margin || y + 0.5 > hi_v + margin) {
          ++outside;
        }
      }
    }
    EXPECT_GT(lit, 10) << "the gripper is drawn";
    EXPECT_LT(lit, frame->width * frame->height / 10) << "most of the frame stays black";
    EXPECT_EQ(outside, 0) << "lit pixels away from the projected gripper";
    Projection hand = camera.Project(r.hand);
    EXPECT_EQ(frame->at(static_cast<int>(hand.u), static_cast<int>(hand.v), 0), 255) << "the hand disc is white";
  }
}

}  // namespace
}  // namespace demogen::generator_render
