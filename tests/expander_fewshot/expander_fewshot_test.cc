// expander-fewshot through the host: paraphrases reach the suite's tasks and plans, the
// planner learns only what the host shows it, and bad input gets a reason.
#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "demogen/config.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/knowledge.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/kinematics.h"
#include "demogen/prompt_expander.h"

namespace demogen {
namespace {

using ::testing::HasSubstr;
using core::tasks::BuildPlanningKnowledge;
using core::tasks::TaskSuite;

class QuietHost final : public HostContext {
 public:
  Logger& logger() override { return NullLogger(); }
  std::string run_dir() const override { return ""; }
  std::string cache_dir() const override { return "/tmp"; }
};

// three phrasings per task, none the suite's own instruction
const std::map<std::string, std::vector<std::string>>& Paraphrases() {
  static const auto* p = new std::map<std::string, std::vector<std::string>>{
      {"button-press-topdown", {"push the button down from above", "press down on the button from overhead", "hit the button from above"}},
      {"button-press-topdown-wall", {"press the button from above, behind the wall", "from overhead, hit the button behind the barrier", "push down on the button from above on the other side of the wall"}},
      {"button-press", {"push the button", "hit the button in front of you", "press the button in"}},
      {"button-press-wall", {"press the button behind the barrier", "push the button on the other side of the wall", "hit the button behind the wall"}},
      {"reach", {"reach the target", "move the gripper to the goal", "touch the target"}},
      {"reach-wall", {"reach the target over the wall", "go to the goal over the barrier", "touch the target over the obstacle"}},
      {"push", {"shove the disc to the target", "push the hockey puck to the goal", "nudge the puck to the target"}},
      {"push-wall", {"push the puck around the barrier to the target", "shove the disc past the wall to the goal", "nudge the puck around the obstacle to the target"}},
      {"door-open", {"swing the door open", "pull the door open", "please open the door"}},
      {"door-close", {"shut the door", "swing the door shut", "push the door closed"}},
      {"door-lock", {"latch the door", "secure the door", "turn the door's lock to locked"}},
      {"door-unlock", {"unlatch the door", "release the lock of the door", "make the door unlocked"}},
      {"drawer-open", {"pull the drawer out", "slide the drawer open", "pull out the drawer"}},
      {"drawer-close", {"push the drawer in", "shut the drawer", "slide the drawer closed"}},
      {"faucet-open", {"twist the faucet to the left", "turn the tap on", "rotate the faucet counterclockwise"}},
      {"faucet-close", {"twist the faucet to the right", "turn the tap off", "shut the faucet"}},
      {"plate-slide", {"push the plate into the cabinet", "slide the dish into the shelf", "glide the plate inside the cabinet"}},
      {"plate-slide-side", {"slide the plate into the cabinet from the side", "push the dish laterally into the shelf", "slide the plate sidewise into the cupboard"}},
      {"plate-slide-back", {"pull the plate back out of the cabinet", "slide the dish backward out of the shelf", "draw the plate backwards out of the cupboard"}},
      {"plate-slide-back-side", {"slide the plate out of the cabinet to the side", "drag the dish laterally out of the shelf", "draw the plate sidewise out of the cupboard"}},
      {"window-open", {"slide the window open", "push the window open", "open the pane"}},
      {"window-close", {"shut the window", "slide the window closed", "push the sash shut"}},
  };
  return *p;
}

class FewShotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto suite = TaskSuite::Load(std::string(DEMOGEN_SOURCE_DIR) + "/configs/tasks");
    ASSERT_TRUE(suite.ok()) << suite.status().ToString();
    suite_ = std::make_unique<TaskSuite>(*suite);
    registry_.SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({DEMOGEN_PLUGIN_DIR}));
    auto info = registry_.Find("prompt_expander", "expander-fewshot");
    ASSERT_TRUE(info.ok()) << info.status().ToString();
    auto e = core::CreatePlugin<PromptExpander>(registry_, **info, Config(), std::make_shared<QuietHost>());
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    expander_ = *e;
  }

  // learns the vocabulary and the examples of `sets`
  void Learn(const std::vector<std::string>& sets) {
    auto k = BuildPlanningKnowledge(*suite_, sets);
    ASSERT_TRUE(k.ok()) << k.status().ToString();
    ASSERT_TRUE(expander_->Learn(*k).ok());
  }

  // learns one made-up task, "reach the beacon", whose example is `steps` in `scene`
  void LearnBeacon(const Scene& scene, std::vector<PlanStep> steps) {
    PlanningKnowledge k;
    k.tasks = {{"find-beacon", "beacon", "reach the beacon"}};
    k.examples = {PlanExample{k.tasks[0], scene, MotionPlan{"find-beacon", std::move(steps), ""}}};
    ASSERT_TRUE(expander_->Learn(k).ok());
  }

  Scene SceneOf(const std::string& task, uint64_t seed) {
    const auto* t = *suite_->Find(task);
    return ApplyLayout(t->BuildScene(), *t->SampleLayout(seed));
  }

  std::unique_ptr<TaskSuite> suite_;
  core::PluginRegistry registry_;
  std::shared_ptr<PromptExpander> expander_;
};

TEST_F(FewShotTest, EveryInstructionOfTheSuiteMatchesItsOwnTask) {
  Learn({});
  for (const std::string& name : suite_->TaskNames()) {
    auto p = expander_->Expand((*suite_->Find(name))->info.instruction);
    ASSERT_TRUE(p.ok()) << name << ": " << p.status().ToString();
    EXPECT_EQ(p->task, name);
  }
}

TEST_F(FewShotTest, ParaphrasesReachTheSameTaskAndTheSamePlan) {
  ASSERT_EQ(Paraphrases().size(), suite_->TaskNames().size());
  for (const auto& [task, phrasings] : Paraphrases()) {
    ASSERT_GE(phrasings.size(), 3u) << task;
    auto fold = core::tasks::OtherFold(*suite_, task);
    ASSERT_TRUE(fold.ok());
    Learn({*fold});
    const std::string& instruction = (*suite_->Find(task))->info.instruction;
    auto reference = expander_->Expand(instruction);
    ASSERT_TRUE(reference.ok()) << reference.status().ToString();
    Scene scene = SceneOf(task, 3);
    auto reference_plan = expander_->Plan(*reference, scene);
    ASSERT_TRUE(reference_plan.ok()) << task << ": " << reference_plan.status().ToString();
    for (const std::string& sentence : phrasings) {
      EXPECT_NE(sentence, instruction);
      auto p = expander_->Expand(sentence);
      ASSERT_TRUE(p.ok()) << "\"" << sentence << "\": " << p.status().ToString();
      EXPECT_EQ(p->task, task) << "\"" << sentence << "\" read as " << p->text;
      auto plan = expander_->Plan(*p, scene);
      ASSERT_TRUE(plan.ok()) << "\"" << sentence << "\": " << plan.status().ToString();
      ASSERT_EQ(plan->steps.size(), reference_plan->steps.size()) << sentence;
      for (size_t i = 0; i < plan->steps.size(); ++i) {
        EXPECT_EQ(plan->steps[i].entity, reference_plan->steps[i].entity) << sentence << " step " << i;
        for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(plan->steps[i].offset[k], reference_plan->steps[i].offset[k], 1e-9) << sentence << " step " << i << "\n" << plan->rationale << "\n" << reference_plan->rationale;
      }
    }
  }
}

TEST_F(FewShotTest, ExpansionEmphasisesActionsAndContextAsTheExamplesDo) {
  Learn({});
  auto p = expander_->Expand("shut the door behind the wall");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_EQ(p->text, "shut the door behind the wall, (Close), (Behind), (Wall)");
  EXPECT_EQ(p->objects, std::vector<std::string>{"door"});
  EXPECT_EQ(p->actions, std::vector<std::string>{"close"});
}

TEST_F(FewShotTest, TheKnowledgeOfAFoldHoldsNoTaskOfTheOtherFold) {
  auto fold1 = *suite_->ResolveSet("fold1");
  auto fold2 = *suite_->ResolveSet("fold2");
  auto k = BuildPlanningKnowledge(*suite_, {"fold1"});
  ASSERT_TRUE(k.ok());
  EXPECT_EQ(k->examples.size(), fold1.size());
  for (const PlanExample& e : k->examples) {
    EXPECT_EQ(std::count(fold2.begin(), fold2.end(), e.task.name), 0) << e.task.name;
  }
  EXPECT_EQ(k->tasks.size(), suite_->TaskNames().size());  // words of every task, plans of fold1 only
}

TEST_F(FewShotTest, AZeroShotPlanIsAdaptedFromAnotherTasksExample) {
  Learn({"fold1"});
  const std::vector<std::string> zero_shot = *suite_->ResolveSet("fold2");
  for (const std::string& task : zero_shot) {
    auto p = expander_->Expand((*suite_->Find(task))->info.instruction);
    ASSERT_TRUE(p.ok());
    auto plan = expander_->Plan(*p, SceneOf(task, 0));
    ASSERT_TRUE(plan.ok()) << task << ": " << plan.status().ToString();
    EXPECT_THAT(plan->rationale, HasSubstr("adapted from few-shot example"));
    EXPECT_THAT(plan->rationale, ::testing::Not(HasSubstr("'" + task + "'"))) << plan->rationale;
  }
}

TEST_F(FewShotTest, AnAntonymMirrorsTheMotionAlongTheArticulation) {
  Learn({"window-open"});
  auto p = expander_->Expand("close the window");
  ASSERT_TRUE(p.ok());
  auto plan = expander_->Plan(*p, SceneOf("window-close", 0));
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  const auto& example = (*suite_->Find("window-open"))->plan.steps;
  ASSERT_EQ(plan->steps.size(), example.size());
  for (size_t i = 0; i < example.size(); ++i) {
    EXPECT_EQ(plan->steps[i].entity, example[i].entity);  // names are kept, never rewritten
    EXPECT_NEAR(plan->steps[i].offset[0], -example[i].offset[0], 1e-9);  // the window slides along x
    EXPECT_NEAR(plan->steps[i].offset[1], example[i].offset[1], 1e-9);
    EXPECT_NEAR(plan->steps[i].offset[2], example[i].offset[2], 1e-9);
  }
}

TEST_F(FewShotTest, WithoutAnExampleAboutTheObjectPlanningSaysSo) {
  Learn({"door-lock", "reach"});
  auto p = expander_->Expand("open the drawer");
  ASSERT_TRUE(p.ok());
  auto plan = expander_->Plan(*p, SceneOf("drawer-open", 0));
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(plan.status().message(), HasSubstr("no few-shot example applies to 'open the drawer'"));
  EXPECT_THAT(plan.status().message(), HasSubstr("none is about the drawer"));
}

TEST_F(FewShotTest, AnUnreachableTargetIsReportedNotClipped) {
  Learn({"reach"});
  auto p = expander_->Expand("reach the goal");
  ASSERT_TRUE(p.ok());
  Scene scene = SceneOf("reach", 0);
  for (Site& s : scene.sites) {
    if (s.name == "goal") s.pos = {0, 0.7, 0.9};  // above the hand's box
  }
  auto plan = expander_->Plan(*p, scene);
  ASSERT_FALSE(plan.ok());
  EXPECT_THAT(plan.status().message(), HasSubstr("unreachable plan: step 0"));
  EXPECT_THAT(plan.status().message(), HasSubstr("outside the hand's reach on z"));
}

TEST_F(FewShotTest, ASentenceNamingNothingKnownFailsWithTheClosestTasks) {
  Learn({});
  auto p = expander_->Expand("bake a cake");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(p.status().message(), HasSubstr("names no object I know"));
  EXPECT_THAT(p.status().message(), HasSubstr("closest known tasks:"));
  auto typo = expander_->Expand("open the drawr");
  ASSERT_FALSE(typo.ok());
  EXPECT_THAT(typo.status().message(), HasSubstr("did you mean 'drawer'"));
  EXPECT_THAT(typo.status().message(), HasSubstr("drawer-open"));
  EXPECT_FALSE(expander_->Expand("   ").ok());
}

TEST_F(FewShotTest, AnAmbiguousSentenceNamesBothReadings) {
  Learn({});
  auto p = expander_->Expand("slide the plate out of the cabinet");
  ASSERT_FALSE(p.ok());
  EXPECT_THAT(p.status().message(), HasSubstr("equally well"));
}

TEST_F(FewShotTest, ExamplesThatDisagreeOnWhatToEmphasiseAreRefused) {
  auto info = registry_.Find("prompt_expander", "expander-fewshot");
  ASSERT_TRUE(info.ok());
  auto config = Config::Parse(
      "examples = [\"open the door => open the door, (Open)\", \"close the drawer => close the drawer, (Close), (Drawer)\"]");
  ASSERT_TRUE(config.ok());
  auto e = core::CreatePlugin<PromptExpander>(registry_, **info, *config, std::make_shared<QuietHost>());
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  auto k = BuildPlanningKnowledge(*suite_, {});
  Status s = (*e)->Learn(*k);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("few-shot example \"open the door\" emphasises (open)"));

  auto bad = Config::Parse("examples = [\"open the door, (Open)\"]");
  ASSERT_TRUE(bad.ok());
  auto refused = core::CreatePlugin<PromptExpander>(registry_, **info, *bad, std::make_shared<QuietHost>());
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("has no \"=>\""));
}

// A scene of made-up names: a marker site, optionally a slab standing between the hand's start
// and the marker (names chosen so that no rule could read them).
Scene MarkerScene(bool slab, const std::string& slab_name = "partition", double slab_x = 0) {
  Scene scene;
  scene.name = "marker-scene";
  Site marker;
  marker.name = "beacon";
  marker.pos = {0, 0.85, 0.1};
  scene.sites.push_back(marker);
  if (slab) {
    Body b;
    b.name = slab_name;
    b.pose.pos = {slab_x, 0.72, 0.06};
    Geom g;
    g.name = slab_name + "_geom";
    g.size = {0.12, 0.01, 0.06};
    b.geoms.push_back(g);
    scene.bodies.push_back(b);
  }
  return scene;
}

PlanStep MoveTo(const std::string& entity, Vec3 offset) {
  PlanStep s;
  s.primitive = "move";
  s.entity = entity;
  s.offset = offset;
  s.gripper = 0;
  s.purpose = "waypoint";
  return s;
}

TEST(StandingSlabsTest, AreFoundFromTheScenesStructureNotFromNames) {
  Scene scene = MarkerScene(true, "anything");
  EXPECT_EQ(StandingSlabs(scene, WorldPoses(scene)).size(), 1u);
  // a slab that carries a moving part (a hinged flap) is part of a mechanism, not an obstacle
  Body flap;
  flap.name = "flap";
  flap.parent = "anything";
  flap.joints.push_back(Joint{});
  flap.joints.back().type = JointType::kHinge;
  Scene hinged = scene;
  hinged.bodies.push_back(flap);
  EXPECT_TRUE(StandingSlabs(hinged, WorldPoses(hinged)).empty());
  // a thick block, and a body of several boxes, are not slabs; nor is one lying under the table top
  Scene thick = scene;
  thick.bodies[0].geoms[0].size = {0.12, 0.05, 0.06};
  EXPECT_TRUE(StandingSlabs(thick, WorldPoses(thick)).empty());
  Scene two = scene;
  two.bodies[0].geoms.push_back(two.bodies[0].geoms[0]);
  EXPECT_TRUE(StandingSlabs(two, WorldPoses(two)).empty());
  Scene sunk = scene;
  sunk.bodies[0].pose.pos[2] = -0.07;
  EXPECT_TRUE(StandingSlabs(sunk, WorldPoses(sunk)).empty());
}

TEST_F(FewShotTest, ADetourIsDroppedWhereTheStraightPathIsClearAndKeptWhereASlabIsInTheWay) {
  // the example climbs over a slab between the hand and the marker, then comes down on it
  const std::vector<PlanStep> over = {MoveTo("beacon", {0, -0.25, 0.2}), MoveTo("beacon", {0, 0, 0.2}),
                                      MoveTo("beacon", {0, 0, 0})};
  LearnBeacon(MarkerScene(true), over);
  auto p = expander_->Expand("reach the beacon");
  ASSERT_TRUE(p.ok()) << p.status().ToString();

  auto kept = expander_->Plan(*p, MarkerScene(true, "screen"));  // the same slab, another name
  ASSERT_TRUE(kept.ok()) << kept.status().ToString();
  EXPECT_EQ(kept->steps.size(), 3u) << kept->rationale;

  auto clear = expander_->Plan(*p, MarkerScene(false));
  ASSERT_TRUE(clear.ok()) << clear.status().ToString();
  ASSERT_EQ(clear->steps.size(), 1u) << clear->rationale;
  EXPECT_EQ(clear->steps[0].offset, (Vec3{0, 0, 0}));
  EXPECT_THAT(clear->rationale, HasSubstr("dropped 2 waypoint(s)"));

  auto aside = expander_->Plan(*p, MarkerScene(true, "partition", 0.4));  // a slab, not in the way
  ASSERT_TRUE(aside.ok()) << aside.status().ToString();
  EXPECT_EQ(aside->steps.size(), 1u) << aside->rationale;

  // waypoints along the straight path (a move cut in pieces) are no detour, slab or not
  LearnBeacon(MarkerScene(true), {MoveTo("beacon", {0, -0.15, 0.06}), MoveTo("beacon", {0, -0.1, 0.04}), MoveTo("beacon", {0, 0, 0})});
  auto straight = expander_->Plan(*p, MarkerScene(false));
  ASSERT_TRUE(straight.ok()) << straight.status().ToString();
  EXPECT_EQ(straight->steps.size(), 3u) << straight->rationale;

  // an example whose straight path was clear has no detour: its waypoints stay everywhere
  LearnBeacon(MarkerScene(false), over);
  auto plain = expander_->Plan(*p, MarkerScene(false));
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_EQ(plain->steps.size(), 3u) << plain->rationale;
}

TEST_F(FewShotTest, AnApproachBeyondReachIsPulledIntoItAndTheTargetItselfIsNot) {
  LearnBeacon(MarkerScene(false), {MoveTo("beacon", {0, -0.3, 0}), MoveTo("beacon", {0, 0, 0})});
  auto p = expander_->Expand("reach the beacon");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  Scene near = MarkerScene(false);
  near.sites[0].pos = {0, 0.5, 0.1};  // the approach, 30 cm in front, would be at y = 0.2
  auto plan = expander_->Plan(*p, near);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  ASSERT_EQ(plan->steps.size(), 2u);
  EXPECT_NEAR(plan->steps[0].offset[1], near.gripper.mocap_low[1] - 0.5, 1e-9);  // on the edge of the reach
  EXPECT_EQ(plan->steps[1].offset, (Vec3{0, 0, 0}));
  EXPECT_THAT(plan->rationale, HasSubstr("pulled the approach"));
  near.sites[0].pos = {0, 0.3, 0.1};  // the beacon itself out of reach: refused, not moved
  auto refused = expander_->Plan(*p, near);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("unreachable plan: step 1"));
}

// A made-up sliding part: a tray on a slide (q in [-0.2, 0]; negative draws it out toward the
// hand along -y, or along the yawed frame), with a bar handle on standoffs in front of it and a
// point 1 cm in front of the bar; optionally a static lid over it, so that nothing reaches the
// tray from above behind the bar's gap. The goal marker lies 19 cm out along the slide.
Scene TrayScene(const std::string& part, bool lid, double yaw = 0) {
  Scene scene;
  scene.name = part + "-scene";
  const Quat turn = AxisAngle({0, 0, 1}, yaw);
  auto box = [](const std::string& name, Vec3 half, Vec3 pos) {
    Geom g;
    g.name = name;
    g.size = half;
    g.pose.pos = pos;
    return g;
  };
  auto rod = [](const std::string& name, double r, double half, Vec3 pos, Vec3 along) {
    Geom g;
    g.name = name;
    g.type = GeomType::kCapsule;
    g.size = {r, half, 0};
    g.pose.pos = pos;
    g.pose.quat = along[0] != 0 ? AxisAngle({0, 1, 0}, M_PI / 2) : AxisAngle({1, 0, 0}, M_PI / 2);
    return g;
  };
  Body housing;
  housing.name = part + "_housing";
  housing.pose.pos = Add({0, 0.6, 0}, Rotate(turn, {0, 0.25, 0}));
  housing.pose.quat = turn;
  housing.geoms.push_back(box(part + "_base", {0.102, 0.1, 0.014}, {0, 0, 0.014}));
  if (lid) housing.geoms.push_back(box(part + "_lid", {0.102, 0.1, 0.008}, {0, 0, 0.16}));
  Body tray;
  tray.name = part;
  tray.parent = housing.name;
  tray.pose.pos = {0, -0.01, 0.09};
  Joint slide;
  slide.name = part + "_slide";
  slide.type = JointType::kSlide;
  slide.axis = {0, 1, 0};
  slide.limited = true;
  slide.lower = -0.2;
  tray.joints.push_back(slide);
  tray.geoms = {box(part + "_front", {0.1, 0.008, 0.052}, {0, -0.082, 0.008}),
                box(part + "_back", {0.1, 0.008, 0.052}, {0, 0.082, 0.008}),
                box(part + "_floor", {0.1, 0.09, 0.008}, {0, 0, -0.052}),
                rod(part + "_standoff_l", 0.009, 0.03, {-0.05, -0.12, 0}, {0, 1, 0}),
                rod(part + "_standoff_r", 0.009, 0.03, {0.05, -0.12, 0}, {0, 1, 0}),
                rod(part + "_bar", 0.009, 0.05, {0, -0.15, 0}, {1, 0, 0})};
  scene.bodies = {housing, tray};
  Site grab;
  grab.name = part + "_grab";
  grab.body = part;
  grab.pos = {0, -0.16, 0};
  Site goal;
  goal.name = "goal";
  goal.pos = Add(housing.pose.pos, Rotate(turn, {0, -0.36, 0.09}));
  scene.sites = {grab, goal};
  return scene;
}

PlanStep StepTo(const std::string& primitive, const std::string& entity, Vec3 offset, double gripper) {
  PlanStep s = MoveTo(entity, offset);
  s.primitive = primitive;
  s.gripper = gripper;
  s.max_steps = 60;
  return s;
}

TEST_F(FewShotTest, APullNoExampleMakesIsComposedFromAnotherPartsPullAlongThePartsOwnSlide) {
  // the example about the tray pushes it in from the front; its mirror would have to come down
  // behind the bar, through the lid
  const std::vector<PlanStep> push_in = {StepTo("move", "tray_grab", {0, -0.06, 0.25}, 1),
                                         StepTo("descend", "tray_grab", {0, -0.06, 0.03}, 1),
                                         StepTo("move", "tray_grab", {0, 0, 0.03}, 1),
                                         StepTo("push", "tray_grab", {0, 0.1, 0.03}, 1)};
  // another part, turned a quarter turn, is drawn out by its bar: fingers open round it, pulled
  const std::vector<PlanStep> draw_out = {StepTo("move", "bin_grab", {0, 0, 0.25}, -1),
                                          StepTo("descend", "bin_grab", {0, 0, -0.02}, -1),
                                          StepTo("pull", "goal", {0.09, 0, -0.02}, -1)};
  PlanningKnowledge k;
  // the task to plan is known by its words (as a zero-shot task is), with no example
  k.tasks = {{"shut-tray", "tray", "close the tray"}, {"open-bin", "bin", "open the bin"}, {"draw-tray", "tray", "open the tray"}};
  const Scene closed_tray = TrayScene("tray", true);
  const Scene bin = TrayScene("bin", false, M_PI / 2);
  k.examples = {PlanExample{k.tasks[0], closed_tray, MotionPlan{"shut-tray", push_in, ""}},
                PlanExample{k.tasks[1], bin, MotionPlan{"open-bin", draw_out, ""}}};
  ASSERT_TRUE(expander_->Learn(k).ok());
  auto p = expander_->Expand("open the tray");
  ASSERT_TRUE(p.ok()) << p.status().ToString();

  auto plan = expander_->Plan(*p, closed_tray);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_THAT(plan->rationale, HasSubstr("composed from few-shot example 'open-bin'"));
  EXPECT_THAT(plan->rationale, HasSubstr("'shut-tray' pushes it the other way"));
  ASSERT_EQ(plan->steps.size(), 3u) << plan->rationale;
  // the approach is carried to the tray's own point (no name rewritten): above it, then down
  // to where the open fingers straddle the bar, the rear one in the gap before the tray's front
  for (size_t i = 0; i < 2; ++i) EXPECT_EQ(plan->steps[i].entity, "tray_grab");
  const Vec3 grab = Add(closed_tray.bodies[0].pose.pos, {0, -0.01 - 0.16, 0.09});
  const Vec3 engaged = Add(grab, plan->steps[1].offset);
  EXPECT_NEAR(engaged[0], grab[0], 1e-6);
  EXPECT_NEAR(engaged[2], grab[2] - 0.02, 1e-6);
  const double rear = engaged[1] + closed_tray.gripper.finger_open;  // the open rear finger
  EXPECT_GT(rear, grab[1] + 0.01 + 0.009);                           // behind the bar
  EXPECT_LT(rear, grab[1] + 0.16 - 0.09);                            // before the front
  // the pull runs along the tray's slide to the goal marker (19 cm, its full range less 1 cm) and
  // the 1 cm the range leaves past it; a point of the world, not a renamed entity
  EXPECT_EQ(plan->steps[2].primitive, "pull");
  EXPECT_EQ(plan->steps[2].entity, "");
  EXPECT_NEAR(plan->steps[2].offset[0], engaged[0], 1e-6);
  EXPECT_NEAR(plan->steps[2].offset[1], engaged[1] - 0.2, 1e-6);
  EXPECT_NEAR(plan->steps[2].offset[2], engaged[2], 1e-6);

  // without a lid the mirror's approach still passes through the tray's front: refused the same
  // way; and with no example that pulls a part, nothing is composed: the planner says why
  k.examples.pop_back();
  ASSERT_TRUE(expander_->Learn(k).ok());
  auto refused = expander_->Plan(*p, closed_tray);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("mirrored, its approach to 'tray_grab' runs the fingers into the scene"));

  // a push whose mirror stays clear (straight down onto the point) is mirrored as before
  k.examples[0].plan.steps = {StepTo("move", "tray_grab", {0, 0, 0.25}, 1), StepTo("descend", "tray_grab", {0, 0, 0.03}, 1),
                              StepTo("push", "tray_grab", {0, 0.1, 0.03}, 1)};
  ASSERT_TRUE(expander_->Learn(k).ok());
  auto mirrored = expander_->Plan(*p, closed_tray);
  ASSERT_TRUE(mirrored.ok()) << mirrored.status().ToString();
  EXPECT_THAT(mirrored->rationale, HasSubstr("adapted from few-shot example 'shut-tray'"));
  EXPECT_NEAR(mirrored->steps[2].offset[1], -0.1, 1e-9);
}

TEST_F(FewShotTest, AWallTheExampleLackedIsClimbedByAFreeMoveAndGoneAroundInContact) {
  // the example, in a scene without a slab, comes in low 25 cm in front of the marker and then
  // moves in contact into it; in a scene with a slab between, the move in contact keeps its
  // height and goes round the slab's nearer end, a free move climbs over the slab. (The marker
  // is a site, not a part: a push of a part is the next test's.)
  PlanStep slide = MoveTo("beacon", {0, 0.02, -0.05});
  slide.primitive = "slide";
  LearnBeacon(MarkerScene(false), {MoveTo("beacon", {0, -0.25, -0.05}), slide});
  auto p = expander_->Expand("reach the beacon");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  const Scene walled = MarkerScene(true);
  auto round = expander_->Plan(*p, walled);
  ASSERT_TRUE(round.ok()) << round.status().ToString();
  ASSERT_EQ(round->steps.size(), 4u) << round->rationale;
  EXPECT_EQ(round->steps[1].purpose, "go around the wall");
  EXPECT_GT(std::abs(round->steps[1].offset[0]), 0.12);      // beyond the slab's end
  EXPECT_NEAR(round->steps[1].offset[2], 0.1 - 0.05, 1e-9);  // at the hand's height
  EXPECT_GT(round->steps[2].offset[1], 0.72 + 0.01);         // past the slab
  EXPECT_EQ(round->steps[3].primitive, "slide");

  LearnBeacon(MarkerScene(false), {MoveTo("beacon", {0, -0.25, -0.05}), MoveTo("beacon", {0, 0.02, -0.05})});
  auto over = expander_->Plan(*p, walled);
  ASSERT_TRUE(over.ok()) << over.status().ToString();
  ASSERT_EQ(over->steps.size(), 4u) << over->rationale;
  EXPECT_EQ(over->steps[1].purpose, "clear the wall");
  EXPECT_GT(over->steps[2].offset[2], 0.06 + 0.06);          // over the slab's top
  EXPECT_THAT(over->rationale, HasSubstr("added two waypoints over the wall"));
}

TEST_F(FewShotTest, APushOfAPartBeyondAWallComesOntoThePushsLineInTheGapWithTheBaseAboveTheWall) {
  // a made-up knob on a slider 13 cm behind where a slab stands in the new scene; the example
  // (no slab) comes in low in front of the knob's point, fingers open, and pushes it head on
  auto knob_scene = [](bool slab, double knob_y, double slab_top) {
    Scene scene = MarkerScene(slab);
    if (slab) {
      scene.bodies[0].pose.pos[2] = slab_top / 2;
      scene.bodies[0].geoms[0].size[2] = slab_top / 2;
    }
    Body knob;
    knob.name = "knob";
    knob.pose.pos = {0, knob_y, 0.1};
    knob.joints.push_back(Joint{});
    knob.joints.back().name = "knob_slide";
    knob.joints.back().type = JointType::kSlide;
    knob.joints.back().axis = {0, 1, 0};
    Geom g;
    g.name = "knob_geom";
    g.size = {0.02, 0.01, 0.02};
    knob.geoms.push_back(g);
    scene.bodies.push_back(knob);
    Site face;
    face.name = "knob_face";
    face.body = "knob";
    scene.sites.push_back(face);
    return scene;
  };
  PlanStep push = MoveTo("knob_face", {0, 0.05, -0.05});
  push.primitive = "push";
  LearnBeacon(knob_scene(false, 0.86, 0), {MoveTo("knob_face", {0, -0.26, -0.05}), push});
  auto p = expander_->Expand("reach the beacon");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  const Gripper g;
  const double open = g.finger_open + g.pad_half[1];  // the open fingers' reach from the hand's axis
  const double base_low = kHandBaseCenter[2] - kHandBaseHalf[2];

  // a 12 cm slab, its far face at y 0.73: the open fingers fit the 13 cm gap; at the push's
  // height (z 0.05) the hand's base would meet the slab's top, so the push rises until the
  // fingers' middle is at the knob's point, the base over the slab
  auto wide = expander_->Plan(*p, knob_scene(true, 0.86, 0.12));
  ASSERT_TRUE(wide.ok()) << wide.status().ToString();
  ASSERT_EQ(wide->steps.size(), 5u) << wide->rationale;
  EXPECT_EQ(wide->steps[1].purpose, "go around the wall");
  EXPECT_EQ(wide->steps[2].purpose, "go around the wall");
  EXPECT_EQ(wide->steps[3].purpose, "come onto the push's line behind the wall");
  const double raised = 0.1 + g.tip_offset;
  for (size_t i = 1; i < 4; ++i) {
    EXPECT_NEAR(wide->steps[i].offset[2], raised, 1e-9) << i;
    EXPECT_GE(wide->steps[i].offset[2] + base_low, 0.12) << i;  // the base over the slab's top
    EXPECT_EQ(wide->steps[i].gripper, 0) << i;                  // open: they fit
  }
  EXPECT_GT(std::abs(wide->steps[2].offset[0]), 0.12);     // beside the slab's end
  EXPECT_NEAR(wide->steps[3].offset[0], 0, 1e-9);          // on the push's line
  EXPECT_NEAR(wide->steps[3].offset[1], (0.73 + 0.86) / 2, 1e-9);  // in the middle of the gap
  EXPECT_EQ(wide->steps[4].primitive, "push");
  EXPECT_NEAR(wide->steps[4].offset[2], g.tip_offset, 1e-9);  // the push at the raised height
  EXPECT_THAT(wide->rationale, HasSubstr("the push raised"));

  // a slab low enough for the base to pass over at the push's own height: the height is kept
  auto low = expander_->Plan(*p, knob_scene(true, 0.86, 0.03));
  ASSERT_TRUE(low.ok()) << low.status().ToString();
  ASSERT_EQ(low->steps.size(), 5u) << low->rationale;
  EXPECT_NEAR(low->steps[3].offset[2], 0.05, 1e-9);
  EXPECT_NEAR(low->steps[4].offset[2], -0.05, 1e-9);

  // a 6 cm gap: the open fingers (10.6 cm across) do not fit, closed ones do; the waypoints
  // close them and the hand stands where the rear finger and the front one have equal room
  auto narrow = expander_->Plan(*p, knob_scene(true, 0.79, 0.12));
  ASSERT_TRUE(narrow.ok()) << narrow.status().ToString();
  ASSERT_EQ(narrow->steps.size(), 5u) << narrow->rationale;
  const double rear = g.finger_open - g.right_range + g.pad_half[1];   // the right finger, on -y
  const double front = g.finger_open - g.left_range + g.pad_half[1];   // the left one
  ASSERT_LT(0.79 - 0.73, 2 * open);
  for (size_t i = 1; i < 4; ++i) EXPECT_EQ(narrow->steps[i].gripper, 1) << i;
  EXPECT_EQ(narrow->steps[4].gripper, 0);  // the push keeps the example's command
  const double y = narrow->steps[3].offset[1];
  EXPECT_NEAR((y - rear) - 0.73, 0.79 - (y + front), 1e-9);
  EXPECT_GT(y - rear, 0.73);
  EXPECT_LT(y + front, 0.79);
  EXPECT_THAT(narrow->rationale, HasSubstr("the fingers closed to fit the gap"));

  // a gap too narrow even for closed fingers: round the end as before, no line in the gap
  auto tight = expander_->Plan(*p, knob_scene(true, 0.75, 0.12));
  ASSERT_TRUE(tight.ok()) << tight.status().ToString();
  ASSERT_EQ(tight->steps.size(), 4u) << tight->rationale;
  EXPECT_THAT(tight->rationale, Not(HasSubstr("push's line")));
}

// A made-up free object: a 10 cm square coaster on two slide joints, a point at its centre and
// the goal marker 15 cm away along `toward` (a unit vector in the table plane).
Scene CoasterScene(Vec3 toward) {
  Scene scene;
  scene.name = "coaster-scene";
  Body coaster;
  coaster.name = "coaster";
  coaster.pose.pos = {0, 0.7, 0.015};
  for (const Vec3& axis : {Vec3{1, 0, 0}, Vec3{0, 1, 0}}) {
    Joint j;
    j.name = axis[0] != 0 ? "coaster_x" : "coaster_y";
    j.type = JointType::kSlide;
    j.axis = axis;
    coaster.joints.push_back(j);
  }
  Geom g;
  g.name = "coaster_geom";
  g.size = {0.05, 0.05, 0.015};
  coaster.geoms.push_back(g);
  scene.bodies = {coaster};
  Site centre;
  centre.name = "coaster_centre";
  centre.body = "coaster";
  Site goal;
  goal.name = "goal";
  goal.pos = Add(coaster.pose.pos, Scale(toward, 0.15));
  scene.sites = {centre, goal};
  return scene;
}

TEST_F(FewShotTest, AFreeObjectDraggedByOneFingerIsDraggedByAFingerWhereTheGoalFrameTurns) {
  // the example drags the coaster toward -y pressing on it with one finger: the hand 6.5 cm
  // before its centre, its left finger (4.7 cm to the hand's +y) over the coaster's near edge
  PlanningKnowledge k;
  k.tasks = {{"drag-coaster", "coaster", "slide the coaster"}};
  k.examples = {PlanExample{k.tasks[0], CoasterScene({0, -1, 0}),
                            MotionPlan{"drag-coaster",
                                       {StepTo("move", "coaster_centre", {0, -0.065, 0.1}, -1),
                                        StepTo("descend", "coaster_centre", {0, -0.065, 0.035}, -1),
                                        StepTo("push", "goal", {0, -0.065, 0.035}, -1)},
                                       ""}}};
  ASSERT_TRUE(expander_->Learn(k).ok());
  auto p = expander_->Expand("slide the coaster");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  // is exactly one finger of the hand at `offset` from the centre over the coaster?
  const Gripper grip;
  auto one_finger = [&](const Vec3& offset) {
    int over = 0;
    for (double side : {-1.0, 1.0}) {
      const double y = offset[1] + side * (grip.finger_open - grip.pad_half[1]);
      over += std::abs(offset[0]) < 0.05 + grip.pad_half[0] - 0.002 && std::abs(y) < 0.05 + 2 * grip.pad_half[1] - 0.002;
    }
    return over == 1;
  };
  ASSERT_TRUE(one_finger({0, -0.065, 0}));

  // the same frame: the example's plan as it is, no shift
  auto same = expander_->Plan(*p, CoasterScene({0, -1, 0}));
  ASSERT_TRUE(same.ok()) << same.status().ToString();
  EXPECT_EQ(same->steps[1].offset, (Vec3{0, -0.065, 0.035}));
  EXPECT_THAT(same->rationale, ::testing::Not(HasSubstr("one finger")));

  // the goal a quarter turn round (+x): the turned hand, 6.5 cm along +x, would have both
  // fingers beside the coaster; it moves so that one finger lands on the turned contact
  auto turned = expander_->Plan(*p, CoasterScene({1, 0, 0}));
  ASSERT_TRUE(turned.ok()) << turned.status().ToString();
  EXPECT_FALSE(one_finger({0.065, 0, 0}));
  const Vec3 at = turned->steps[1].offset;
  EXPECT_TRUE(one_finger(at)) << at[0] << " " << at[1];
  EXPECT_NEAR(at[2], 0.035, 1e-9);
  EXPECT_THAT(turned->rationale, HasSubstr("with one finger"));
  // every step carried in the goal frame moves by the same shift
  const Vec3 shift = Sub(at, Vec3{0.065, 0, 0.035});
  EXPECT_NEAR(turned->steps[2].offset[0], 0.065 + shift[0], 1e-9);
  EXPECT_NEAR(turned->steps[2].offset[1], shift[1], 1e-9);

  // the goal half a turn round (+y): the turned hand still has a finger on the coaster (the
  // other one): carried as it is
  auto back = expander_->Plan(*p, CoasterScene({0, 1, 0}));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_NEAR(Norm(Sub(back->steps[1].offset, Vec3{0, 0.065, 0.035})), 0, 1e-9);
  EXPECT_THAT(back->rationale, ::testing::Not(HasSubstr("one finger")));

  // an example whose hand descends at `at` from the centre and pushes on toward the goal from
  // there, planned for the goal along +x: where the descent lands, with no shift noted
  auto carried = [&](const Vec3& at) {
    k.examples[0].plan.steps = {StepTo("move", "coaster_centre", {at[0], at[1], 0.1}, -1),
                                StepTo("descend", "coaster_centre", {at[0], at[1], 0.035}, -1),
                                StepTo("push", "goal", {at[0], at[1], 0.035}, -1)};
    EXPECT_TRUE(expander_->Learn(k).ok());
    auto plan = expander_->Plan(*p, CoasterScene({1, 0, 0}));
    EXPECT_TRUE(plan.ok()) << plan.status().ToString();
    if (!plan.ok()) return Vec3{1, 1, 1};
    EXPECT_THAT(plan->rationale, ::testing::Not(HasSubstr("one finger")));
    return plan->steps[1].offset;
  };
  // a push (the hand behind the coaster, one finger over its far edge) meets the coaster
  // whatever touches it: carried as it is, turned
  EXPECT_NEAR(Norm(Sub(carried({0, 0.065, 0}), Vec3{-0.065, 0, 0.035})), 0, 1e-9);
  // a push with both fingers round the object (a hand centred on it) is carried as it was
  EXPECT_NEAR(Norm(Sub(carried({0, 0, 0}), Vec3{0, 0, 0.035})), 0, 1e-9);
}

// CoasterScene with a shelf, a fixed 20 x 2 cm board 4 cm high standing 15 cm from the
// coaster's centre along `side` (a unit vector in the table plane), turned with it
Scene ShelfScene(Vec3 toward, Vec3 side) {
  Scene scene = CoasterScene(toward);
  Body shelf;
  shelf.name = "shelf";
  const double yaw = std::atan2(side[1], side[0]) - std::atan2(1.0, 0.0);  // the board's y along `side`
  shelf.pose.pos = Add(scene.bodies[0].pose.pos, Vec3{0.15 * side[0], 0.15 * side[1], 0.005});
  shelf.pose.quat = AxisAngle({0, 0, 1}, yaw);
  Geom board;
  board.name = "shelf_board";
  board.size = {0.1, 0.01, 0.02};
  shelf.geoms.push_back(board);
  scene.bodies.push_back(shelf);
  return scene;
}

TEST_F(FewShotTest, APointOfTheWorldAnExampleDraggedItsObjectToIsCarriedInTheFrameOfTheFixtureBesideIt) {
  // the example drags the coaster away from the shelf behind it (+y) to a point of the world
  // 10 cm to the side and 10 cm forward of where the coaster stood, whatever its goal, then on
  // to the goal marker
  const Vec3 start{0, 0.7, 0.015};
  PlanningKnowledge k;
  k.tasks = {{"drag-coaster", "coaster", "slide the coaster"}};
  k.examples = {PlanExample{k.tasks[0], ShelfScene({0, -1, 0}, {0, 1, 0}),
                            MotionPlan{"drag-coaster",
                                       {StepTo("move", "coaster_centre", {0, 0, 0.1}, -1),
                                        StepTo("descend", "coaster_centre", {0, 0, 0.035}, -1),
                                        StepTo("push", "", Add(start, Vec3{0.1, -0.1, 0.035}), -1),
                                        StepTo("push", "goal", {0, 0, 0.035}, -1)},
                                       ""}}};
  ASSERT_TRUE(expander_->Learn(k).ok());
  auto p = expander_->Expand("slide the coaster");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  auto point = [&](const Scene& scene) {
    auto plan = expander_->Plan(*p, scene);
    EXPECT_TRUE(plan.ok()) << plan.status().ToString();
    if (!plan.ok()) return Vec3{1, 1, 1};
    EXPECT_EQ(plan->steps.size(), 4u) << plan->rationale;
    if (plan->steps.size() != 4) return Vec3{1, 1, 1};
    EXPECT_EQ(plan->steps[2].entity, "") << "still a point of the world";
    EXPECT_THAT(plan->rationale, HasSubstr("step 3 goes to a point of the example's world"));
    return plan->steps[2].offset;
  };
  // the example's own scene: the point itself
  EXPECT_NEAR(Norm(Sub(point(k.examples[0].scene), Add(start, Vec3{0.1, -0.1, 0.035}))), 0, 1e-9);
  // the shelf a quarter turn round (at the coaster's -x), the goal where it was: the point turns
  // with the shelf, not with the goal (which has not turned)
  EXPECT_NEAR(Norm(Sub(point(ShelfScene({0, -1, 0}, {-1, 0, 0})), Add(start, Vec3{0.1, 0.1, 0.035}))), 0, 1e-9);
  EXPECT_THAT(expander_->Plan(*p, ShelfScene({0, -1, 0}, {-1, 0, 0}))->rationale, HasSubstr("the fixture 'shelf' beside it"));
  // the coaster elsewhere on the table: the point goes with it
  Scene moved = ShelfScene({0, -1, 0}, {0, 1, 0});
  for (Body& b : moved.bodies) b.pose.pos[0] += 0.2;
  for (Site& site : moved.sites) site.pos[0] += site.body.empty() ? 0.2 : 0;
  EXPECT_NEAR(Norm(Sub(point(moved), Add(start, Vec3{0.3, -0.1, 0.035}))), 0, 1e-9);
  // no fixture in either scene: the point turns with the coaster's goal frame (the goal a
  // quarter turn round, toward +x)
  k.examples[0].scene = CoasterScene({0, -1, 0});
  ASSERT_TRUE(expander_->Learn(k).ok());
  EXPECT_NEAR(Norm(Sub(point(CoasterScene({1, 0, 0})), Add(start, Vec3{0.1, 0.1, 0.035}))), 0, 1e-9);
  EXPECT_NEAR(Norm(Sub(point(CoasterScene({0, -1, 0})), Add(start, Vec3{0.1, -0.1, 0.035}))), 0, 1e-9);
}

// A made-up free block (4 cm, a free joint) on the table at (0, 0.6) with a point at its centre,
// the goal marker on the table at (0, 0.78); with `wall`, a fixed block of wood 10 cm high and
// 4 cm thick across the way at y 0.7 (too thick for a standing slab, which rule 4 would go
// round) and, with `lid`, a plank 15 cm up over the goal.
Scene BlockScene(bool wall, bool lid) {
  Scene scene;
  scene.name = "block-scene";
  Body block;
  block.name = "block";
  block.pose.pos = {0, 0.6, 0.02};
  Joint free;
  free.name = "block_free";
  free.type = JointType::kFree;
  block.joints.push_back(free);
  Geom cube;
  cube.name = "block_geom";
  cube.size = {0.02, 0.02, 0.02};
  block.geoms.push_back(cube);
  scene.bodies = {block};
  auto board = [&](const std::string& name, Vec3 at, Vec3 half) {
    Body b;
    b.name = name;
    b.pose.pos = at;
    Geom g;
    g.name = name + "_geom";
    g.size = half;
    b.geoms.push_back(g);
    scene.bodies.push_back(b);
  };
  if (wall) board("board", {0, 0.7, 0.05}, {0.15, 0.02, 0.05});
  if (lid) board("plank", {0, 0.78, 0.155}, {0.1, 0.06, 0.005});
  Site centre;
  centre.name = "block_centre";
  centre.body = "block";
  Site goal;
  goal.name = "goal";
  goal.pos = {0, 0.78, 0.02};
  scene.sites = {centre, goal};
  return scene;
}

TEST_F(FewShotTest, AnActionNoExampleHasOnAFreeObjectIsACarryOverWhatStandsInItsWay) {
  // the example grasps the block and carries it along the table to the goal; the task to plan
  // ("put the block ...") has an action no example has
  PlanningKnowledge k;
  k.tasks = {{"move-block", "block", "move the block to the goal"}, {"bin-block", "block", "put the block behind the board"}};
  const std::vector<PlanStep> carry = {StepTo("move", "block_centre", {0, 0, 0.15}, -1), StepTo("descend", "block_centre", {0, 0, 0.03}, -1),
                                       StepTo("grip", "block_centre", {0, 0, 0}, 1), StepTo("slide", "goal", {0, 0, 0.03}, 1)};
  k.examples = {PlanExample{k.tasks[0], BlockScene(false, false), MotionPlan{"move-block", carry, ""}}};
  ASSERT_TRUE(expander_->Learn(k).ok());
  auto p = expander_->Expand("put the block behind the board");
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  ASSERT_EQ(p->task, "bin-block");

  // the board in the way: lifted until the block's bottom is the wall margin (3 cm) above the
  // board's top (10 cm), the hand 5 cm above the block's bottom as it grasped it; over the
  // goal at that height; down to where the example's carry ended
  auto over = expander_->Plan(*p, BlockScene(true, false));
  ASSERT_TRUE(over.ok()) << over.status().ToString();
  ASSERT_EQ(over->steps.size(), 6u) << over->rationale;
  EXPECT_THAT(over->rationale, HasSubstr("composed from few-shot example 'move-block'"));
  EXPECT_THAT(over->rationale, HasSubstr("meets 'board_geom'"));
  EXPECT_THAT(over->rationale, HasSubstr("the plan ends holding 'block_centre' there"));
  const double z = 0.1 + 0.03 + 0.05;
  EXPECT_EQ(over->steps[3].entity, "");
  EXPECT_NEAR(Norm(Sub(over->steps[3].offset, Vec3{0, 0.6, z})), 0, 1e-9);
  EXPECT_EQ(over->steps[4].entity, "goal");
  EXPECT_NEAR(Norm(Sub(over->steps[4].offset, Vec3{0, 0, z - 0.02})), 0, 1e-9);
  EXPECT_EQ(over->steps[5].entity, "goal");
  EXPECT_NEAR(Norm(Sub(over->steps[5].offset, Vec3{0, 0, 0.03})), 0, 1e-9);
  for (size_t i = 3; i < 6; ++i) EXPECT_EQ(over->steps[i].gripper, 1) << "the fingers stay closed";

  // nothing in the way: the example's own carry
  auto clear = expander_->Plan(*p, BlockScene(false, false));
  ASSERT_TRUE(clear.ok()) << clear.status().ToString();
  ASSERT_EQ(clear->steps.size(), carry.size());
  EXPECT_EQ(clear->steps[3].entity, "goal");
  EXPECT_THAT(clear->rationale, HasSubstr("the straight carry is clear"));

  // a plank over the goal, low enough that the block carried over the board meets it: refused,
  // naming it
  auto lid = expander_->Plan(*p, BlockScene(true, true));
  ASSERT_FALSE(lid.ok());
  EXPECT_THAT(lid.status().message(), HasSubstr("no carry could be composed"));
  EXPECT_THAT(lid.status().message(), HasSubstr("meets 'plank_geom'"));

  // an example whose fingers close 10 cm above the block (and catch it later, coming down as
  // it carries): the grasp holds nothing to lift, refused
  k.examples[0].plan.steps[1].offset = {0, 0, 0.1};
  ASSERT_TRUE(expander_->Learn(k).ok());
  auto above = expander_->Plan(*p, BlockScene(true, false));
  ASSERT_FALSE(above.ok());
  EXPECT_THAT(above.status().message(), HasSubstr("do not hold 'block_centre'"));
  k.examples[0].plan.steps[1].offset = {0, 0, 0.03};

  // an example that pushes the block with open fingers has no grasp to carry with: refused,
  // saying so
  k.examples[0].plan.steps[2].gripper = -1;
  k.examples[0].plan.steps[3].gripper = -1;
  ASSERT_TRUE(expander_->Learn(k).ok());
  auto push = expander_->Plan(*p, BlockScene(true, false));
  ASSERT_FALSE(push.ok());
  EXPECT_THAT(push.status().message(), HasSubstr("do not close on 'block_centre'"));
}

TEST_F(FewShotTest, AnActionWordBetweenTheAndAnObjectDescribesTheObject) {
  Learn({});
  // "open" in "the open drawer" is what the drawer is, not what to do with it
  auto close = expander_->Expand("close the open drawer");
  ASSERT_TRUE(close.ok()) << close.status().ToString();
  EXPECT_EQ(close->task, "drawer-close");
  auto open = expander_->Expand("open the drawer");
  ASSERT_TRUE(open.ok()) << open.status().ToString();
  EXPECT_EQ(open->task, "drawer-open");
}

TEST_F(FewShotTest, PlanningBeforeLearningIsAPreconditionError) {
  auto p = expander_->Plan(ExpandedPrompt{}, Scene{});
  EXPECT_EQ(p.status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace demogen
