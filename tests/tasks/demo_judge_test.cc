// The demo judge on scenes made up here, none of them a task of the suite: each rule is
// checked by a replay that keeps it and one that breaks it.
#include "demogen/core/tasks/demo_judge.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "demogen/kinematics.h"

namespace demogen::core::tasks {
namespace {

using ::testing::HasSubstr;

// a fixed slab, a lid on a hinge (range [0, 1.5]) under a fixed base, a free cube, a goal marker
Scene TestScene() {
  Scene scene;
  scene.name = "judge-test";
  Body slab;
  slab.name = "slab";
  slab.pose.pos = {0, 0.6, -0.05};
  Geom top;
  top.name = "slab_top";
  top.type = GeomType::kBox;
  top.size = {0.5, 0.5, 0.05};
  slab.geoms.push_back(top);
  scene.bodies.push_back(slab);

  Body base;
  base.name = "chestBase";
  base.pose.pos = {0.3, 0.8, 0};
  scene.bodies.push_back(base);
  Body lid;
  lid.name = "chest_part";
  lid.parent = "chestBase";
  Joint hinge;
  hinge.name = "j0";
  hinge.type = JointType::kHinge;
  hinge.limited = true;
  hinge.lower = 0;
  hinge.upper = 1.5;
  lid.joints.push_back(hinge);
  scene.bodies.push_back(lid);

  Body cube;
  cube.name = "b7";
  cube.pose.pos = {0, 0.6, 0.02};
  Joint free;
  free.name = "b7_free";
  free.type = JointType::kFree;
  cube.joints.push_back(free);
  Geom g;
  g.name = "cube";
  g.type = GeomType::kBox;
  g.size = {0.02, 0.02, 0.02};
  cube.geoms.push_back(g);
  scene.bodies.push_back(cube);

  Site marker;
  marker.name = "target";
  marker.pos = {0.2, 0.7, 0.02};
  scene.sites.push_back(marker);
  Site tip;
  tip.name = "part_tip";
  tip.body = "chest_part";
  tip.pos = {0.1, 0, 0};
  scene.sites.push_back(tip);
  return scene;
}

// a readout of TestScene: the lid at angle q, the cube at `cube`, the hand at `hand`
Readout At(double q, const Vec3& cube, const Vec3& hand) {
  Readout r;
  r.hand = hand;
  r.right_tip = {hand[0], hand[1] - 0.01, hand[2] - 0.045};
  r.left_tip = {hand[0], hand[1] + 0.01, hand[2] - 0.045};
  r.bodies = {Pose{{0, 0.6, -0.05}, {1, 0, 0, 0}}, Pose{{0.3, 0.8, 0}, {1, 0, 0, 0}},
              Pose{{0.3, 0.8, 0}, AxisAngle({0, 0, 1}, q)}, Pose{cube, {1, 0, 0, 0}}};
  r.sites = {{0.2, 0.7, 0.02}, Transform(r.bodies[2], {0.1, 0, 0})};
  r.joints = {q, cube[0], cube[1], cube[2], 1, 0, 0, 0};
  return r;
}

ExpandedPrompt Prompt(std::vector<std::string> objects, std::vector<std::string> actions = {"move"}) {
  ExpandedPrompt p;
  p.objects = std::move(objects);
  p.actions = std::move(actions);
  return p;
}

// a replay of n steps interpolating between two readouts' lid angle, cube and hand
struct Replay {
  std::vector<Readout> readouts;
  std::vector<Action> actions;
};
Replay Between(double q0, double q1, Vec3 c0, Vec3 c1, Vec3 h0, Vec3 h1, int n = 20) {
  Replay r;
  for (int t = 0; t <= n; ++t) {
    const double s = static_cast<double>(t) / n;
    auto lerp = [&](const Vec3& a, const Vec3& b) { return Add(a, Scale(Sub(b, a), s)); };
    r.readouts.push_back(At(q0 + (q1 - q0) * s, lerp(c0, c1), lerp(h0, h1)));
    if (t > 0) r.actions.push_back({0.5, 0, 0, -1});
  }
  return r;
}

const Vec3 kCube{0, 0.6, 0.02};
const Vec3 kHand{0, 0.5, 0.2};

TEST(DemoJudgeTest, AJointedPartMovedTowardTheFarEndOfItsRangeIsConsistentAndAccomplishedFarEnough) {
  const Scene scene = TestScene();
  // the lid is named by a word inside its base's name and its own; it moves from 0 toward 1.5
  auto far = Between(0, 1.0, kCube, kCube, kHand, kHand);
  auto v = JudgeDemo(scene, "", Prompt({"chest"}), far.readouts, far.actions, 1);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_TRUE(v->physical) << (v->faults.empty() ? "" : v->faults.front());
  EXPECT_TRUE(v->consistent) << v->why;
  EXPECT_TRUE(v->accomplished) << v->why;
  EXPECT_TRUE(v->accepted());
  EXPECT_NEAR(v->measure, 1.0 / 1.5, 1e-9);
  EXPECT_THAT(v->subject, HasSubstr("chest_part"));

  auto little = Between(0, 0.15, kCube, kCube, kHand, kHand);  // 0.1 of the way
  v = JudgeDemo(scene, "", Prompt({"chest"}), little.readouts, little.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE(v->consistent);
  EXPECT_FALSE(v->accomplished) << v->why;

  // started near the upper end: the far end is the lower one, and moving up is the wrong way
  auto wrong = Between(1.2, 1.45, kCube, kCube, kHand, kHand);
  v = JudgeDemo(scene, "", Prompt({"chest"}), wrong.readouts, wrong.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->consistent) << v->why;
  auto back = Between(1.2, 0.1, kCube, kCube, kHand, kHand);
  v = JudgeDemo(scene, "", Prompt({"chest"}), back.readouts, back.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE(v->accomplished) << v->why;

  // nothing moved
  auto still = Between(0, 0, kCube, kCube, kHand, kHand);
  v = JudgeDemo(scene, "", Prompt({"chest"}), still.readouts, still.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->consistent);
}

TEST(DemoJudgeTest, AJointedPartWithAGoalMarkerMovesTowardTheJointValueThatReachesIt) {
  Scene scene = TestScene();
  // a marker where the lid's tip is at angle 0.1 (tip 10 cm from the hinge along x at 0)
  const Vec3 mark{0.3 + 0.1 * std::cos(0.1), 0.8 + 0.1 * std::sin(0.1), 0};
  Site site;
  site.name = "mark";
  site.pos = mark;
  scene.sites.push_back(site);
  auto with_mark = [&](Replay r) {
    for (auto& readout : r.readouts) readout.sites.push_back(mark);
    return r;
  };
  // from 0.6 to 0.15: toward the marker's angle, though away from the range's far end (1.5)
  auto toward = with_mark(Between(0.6, 0.15, kCube, kCube, kHand, kHand));
  auto v = JudgeDemo(scene, "mark", Prompt({"chest"}), toward.readouts, toward.actions, 1);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_TRUE(v->consistent) << v->why;
  EXPECT_TRUE(v->accomplished) << v->why;
  EXPECT_NEAR(v->measure, 0.45 / 0.5, 0.02);
  EXPECT_THAT(v->why, HasSubstr("nearest the goal marker"));
  // the far end's way is the wrong one here
  auto away = with_mark(Between(0.6, 1.2, kCube, kCube, kHand, kHand));
  v = JudgeDemo(scene, "mark", Prompt({"chest"}), away.readouts, away.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->consistent) << v->why;
  // a quarter of the way: consistent, not accomplished
  auto partway = with_mark(Between(0.6, 0.48, kCube, kCube, kHand, kHand));
  v = JudgeDemo(scene, "mark", Prompt({"chest"}), partway.readouts, partway.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE(v->consistent) << v->why;
  EXPECT_FALSE(v->accomplished) << v->why;
}

TEST(DemoJudgeTest, AnObjectNamedByItsGeometryMustEndNearTheGoalMarker) {
  const Scene scene = TestScene();
  const Vec3 goal{0.2, 0.7, 0.02};
  auto there = Between(0, 0, kCube, {0.19, 0.69, 0.02}, kHand, kHand);
  auto v = JudgeDemo(scene, "target", Prompt({"cube", "target"}), there.readouts, there.actions, 1);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_TRUE(v->consistent) << v->why;
  EXPECT_TRUE(v->accomplished) << v->why;
  EXPECT_THAT(v->subject, HasSubstr("b7"));

  auto halfway = Between(0, 0, kCube, Scale(Add(kCube, goal), 0.5), kHand, kHand);
  v = JudgeDemo(scene, "target", Prompt({"cube"}), halfway.readouts, halfway.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE(v->consistent);
  EXPECT_FALSE(v->accomplished) << v->why;

  auto away = Between(0, 0, kCube, {-0.1, 0.55, 0.02}, kHand, kHand);
  v = JudgeDemo(scene, "target", Prompt({"cube"}), away.readouts, away.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->consistent) << v->why;

  // a word the scene has no name for stands for its one free object
  v = JudgeDemo(scene, "target", Prompt({"widget"}), there.readouts, there.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE(v->accomplished);
  EXPECT_THAT(v->subject, HasSubstr("one free object"));

  // the hand reaching the goal does not move the cube there
  auto hand_only = Between(0, 0, kCube, kCube, kHand, {0.2, 0.7, 0.065});
  v = JudgeDemo(scene, "target", Prompt({"cube"}), hand_only.readouts, hand_only.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->consistent);
}

TEST(DemoJudgeTest, AGoalMarkerNamedByThePromptIsForTheHandToReach) {
  const Scene scene = TestScene();
  auto reach = Between(0, 0, kCube, kCube, kHand, {0.2, 0.7, 0.065});
  auto v = JudgeDemo(scene, "target", Prompt({"target"}), reach.readouts, reach.actions, 1);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_TRUE(v->accomplished) << v->why;
  EXPECT_THAT(v->subject, HasSubstr("the hand"));

  auto short_of_it = Between(0, 0, kCube, kCube, kHand, {0.1, 0.6, 0.15});
  v = JudgeDemo(scene, "target", Prompt({"target"}), short_of_it.readouts, short_of_it.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->accomplished) << v->why;
}

TEST(DemoJudgeTest, PhysicalFaultsAreFoundAndNamed) {
  const Scene scene = TestScene();
  auto good = Between(0, 1.0, kCube, kCube, kHand, kHand);

  auto out_of_range = good;
  out_of_range.actions[3] = {1.5, 0, 0, 0};
  auto v = JudgeDemo(scene, "", Prompt({"chest"}), out_of_range.readouts, out_of_range.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->physical);
  ASSERT_EQ(v->faults.size(), 1u);
  EXPECT_THAT(v->faults[0], HasSubstr("action 3[0]"));
  EXPECT_FALSE(v->accepted());

  auto beyond = Between(0, 2.4, kCube, kCube, kHand, kHand);  // 0.9 past a span of 1.5
  v = JudgeDemo(scene, "", Prompt({"chest"}), beyond.readouts, beyond.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->physical);
  EXPECT_THAT(v->faults[0], HasSubstr("joint j0"));

  // the cube sinks 2 cm into the fixed slab (its top at z = 0)
  auto sunk = Between(0, 1.0, kCube, {0, 0.6, 0.0}, kHand, kHand);
  v = JudgeDemo(scene, "", Prompt({"chest"}), sunk.readouts, sunk.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->physical);
  EXPECT_THAT(v->faults[0], testing::StartsWith("b7 "));
  EXPECT_THAT(v->faults[0], HasSubstr("cm inside slab at step"));
  // resting on it, 5 mm in, is within the tolerance
  auto resting = Between(0, 1.0, kCube, {0, 0.6, 0.015}, kHand, kHand);
  v = JudgeDemo(scene, "", Prompt({"chest"}), resting.readouts, resting.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_TRUE(v->physical) << v->faults.front();

  // the fingertips pushed through the slab
  auto through = Between(0, 1.0, kCube, kCube, kHand, {0, 0.5, 0.0});
  v = JudgeDemo(scene, "", Prompt({"chest"}), through.readouts, through.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->physical);
  EXPECT_THAT(v->faults[0], HasSubstr("fingertip"));

  // a body jumping 20 cm between two control steps
  auto jump = good;
  jump.readouts[10] = At(0.5, {0, 0.8, 0.02}, kHand);
  v = JudgeDemo(scene, "", Prompt({"chest"}), jump.readouts, jump.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->physical);
  EXPECT_THAT(v->faults[0], HasSubstr("b7 moved 20.0 cm in one control step"));
}

TEST(DemoJudgeTest, APromptNamingNothingThatMovesIsInconsistentAndSaysWhy) {
  Scene scene = TestScene();
  Body second = scene.bodies[3];
  second.name = "b8";
  second.joints[0].name = "b8_free";
  scene.bodies.push_back(second);  // two free objects: neither stands for an unknown word
  auto replay = Between(0, 1.0, kCube, kCube, kHand, kHand);
  for (auto& r : replay.readouts) {
    r.bodies.push_back(r.bodies[3]);
    const std::vector<double> cube(r.joints.begin() + 1, r.joints.begin() + 8);
    r.joints.insert(r.joints.end(), cube.begin(), cube.end());
  }
  auto v = JudgeDemo(scene, "", Prompt({"banana"}), replay.readouts, replay.actions, 1);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_FALSE(v->consistent);
  EXPECT_FALSE(v->accomplished);
  EXPECT_THAT(v->why, HasSubstr("(banana) name nothing that moves"));
  // the fixed slab is named, but it cannot move
  v = JudgeDemo(scene, "", Prompt({"slab"}), replay.readouts, replay.actions, 1);
  ASSERT_TRUE(v.ok());
  EXPECT_FALSE(v->consistent);
}

TEST(DemoJudgeTest, ReadoutsThatDoNotFitAreRefused) {
  const Scene scene = TestScene();
  auto replay = Between(0, 1.0, kCube, kCube, kHand, kHand);
  auto v = JudgeDemo(scene, "", Prompt({"chest"}), replay.readouts, replay.actions, 2);
  EXPECT_FALSE(v.ok());
  EXPECT_THAT(std::string(v.status().message()), HasSubstr("21 readouts for 20 actions of 2 control step(s)"));
  replay.readouts[4].joints.pop_back();
  v = JudgeDemo(scene, "", Prompt({"chest"}), replay.readouts, replay.actions, 1);
  EXPECT_FALSE(v.ok());
  v = JudgeDemo(scene, "nowhere", Prompt({"chest"}), Between(0, 1, kCube, kCube, kHand, kHand).readouts,
                replay.actions, 1);
  EXPECT_FALSE(v.ok());
  EXPECT_THAT(std::string(v.status().message()), HasSubstr("'nowhere' is not a site"));
}

}  // namespace
}  // namespace demogen::core::tasks
