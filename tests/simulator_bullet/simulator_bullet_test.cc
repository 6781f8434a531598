// Tests of the Bullet simulator backend: the plugin is loaded through the host's registry and
// simulates small Scenes built inline; the timing targets are MuJoCo's measured numbers
// (spec §3.2-§3.3).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/scene.h"
#include "demogen/simulator.h"

namespace demogen {
namespace {

using ::testing::HasSubstr;

// loads libsimulator-bullet.so once and creates simulators from it
class BulletPlugin {
 public:
  static BulletPlugin& Get() {
    static BulletPlugin* plugin = new BulletPlugin;
    return *plugin;
  }
  std::shared_ptr<Simulator> Create(const std::string& toml = "") {
    if (info_ == nullptr) return nullptr;
    auto config = Config::Parse(toml);
    if (!config.ok()) return nullptr;
    auto host = std::make_shared<core::PluginHost>("simulator-bullet", "", "");
    auto sim = core::CreatePlugin<Simulator>(registry_, *info_, *config, host);
    if (!sim.ok()) {
      error_ = sim.status().ToString();
      return nullptr;
    }
    return *sim;
  }
  const std::string& error() const { return error_; }

 private:
  BulletPlugin() {
    auto loaded = registry_.LoadLibrary(DEMOGEN_PLUGIN_DIR "/libsimulator-bullet.so");
    if (!loaded.ok()) {
      error_ = loaded.status().ToString();
      return;
    }
    for (const auto* p : *loaded) {
      if (p->kind == "simulator" && p->name == "simulator-bullet") info_ = p;
    }
    if (info_ == nullptr) error_ = "the library declares no simulator named simulator-bullet";
  }
  core::PluginRegistry registry_;
  const core::PluginInfo* info_ = nullptr;
  std::string error_;
};

Body Table() {
  Body table;
  table.name = "table";
  Geom top;
  top.name = "table_top";
  top.type = GeomType::kBox;
  top.size = {0.7, 0.4, 0.46};
  top.pose.pos = {0, 0.6, -0.46};
  table.geoms.push_back(top);
  return table;
}

Scene TableScene() {
  Scene scene;
  scene.name = "table";
  scene.bodies.push_back(Table());
  return scene;
}

Quat AboutX(double angle) { return {std::cos(angle / 2), std::sin(angle / 2), 0, 0}; }

// a puck as in reach/push: cylinder r 0.02, half height 0.02, 0.75 kg
Body Puck(const Vec3& pos) {
  Body puck;
  puck.name = "puck";
  puck.pose.pos = pos;
  puck.mass = 0.75;
  puck.inertia = {8.8e-4, 8.8e-4, 8.8e-4};
  Joint free;
  free.name = "puck_free";
  free.type = JointType::kFree;
  puck.joints.push_back(free);
  Geom g;
  g.name = "puck_geom";
  g.type = GeomType::kCylinder;
  g.size = {0.02, 0.02, 0};
  puck.geoms.push_back(g);
  return puck;
}

class SimulatorBulletTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sim_ = BulletPlugin::Get().Create();
    ASSERT_NE(sim_, nullptr) << BulletPlugin::Get().error();
  }

  Readout Read() {
    auto r = sim_->Read();
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? *r : Readout{};
  }
  void StepTo(const Vec3& mocap, double grip, int steps = 1) {
    for (int i = 0; i < steps; ++i) {
      Status s = sim_->Step({mocap, grip});
      ASSERT_TRUE(s.ok()) << s.ToString();
    }
  }
  static double Openness(const Readout& r) {
    double d = std::sqrt(std::pow(r.right_tip[0] - r.left_tip[0], 2) +
                         std::pow(r.right_tip[1] - r.left_tip[1], 2) +
                         std::pow(r.right_tip[2] - r.left_tip[2], 2));
    return std::clamp(d / 0.1, 0.0, 1.0);
  }

  std::shared_ptr<Simulator> sim_;
};

TEST_F(SimulatorBulletTest, SettledHandMatchesMuJoCo) {
  ASSERT_TRUE(sim_->Build(TableScene()).ok());
  Layout layout;
  layout.mocap = {0, 0.6, 0.2};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  Readout r = Read();
  std::printf("[ measured ] settled hand for mocap (0, 0.6, 0.2): (%.5f, %.5f, %.5f)\n", r.hand[0], r.hand[1],
              r.hand[2]);
  // MuJoCo: (0.00615, 0.60019, 0.19430)
  EXPECT_NEAR(r.hand[0], 0.00615, 0.002);
  EXPECT_NEAR(r.hand[1], 0.60019, 0.002);
  EXPECT_NEAR(r.hand[2], 0.19430, 0.002);
  // fingertips 4.5 cm below the hand, 10 cm apart when open
  EXPECT_NEAR(r.right_tip[2], r.hand[2] - 0.045, 1e-6);
  EXPECT_NEAR(r.left_tip[1] - r.right_tip[1], 0.1, 1e-3);
  EXPECT_NEAR(Openness(r), 1.0, 1e-2);
  EXPECT_DOUBLE_EQ(r.time, 0);
  // MuJoCo: (0, 0.4, 0.2) -> (0.00592, 0.39968, 0.19493); (-0.5, 0.6, 0.2) -> (-0.49890, 0.60584, 0.19520)
  layout.mocap = {0, 0.4, 0.2};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  r = Read();
  EXPECT_NEAR(r.hand[0], 0.00592, 0.002);
  EXPECT_NEAR(r.hand[1], 0.39968, 0.002);
  EXPECT_NEAR(r.hand[2], 0.19493, 0.002);
  // at the far left MuJoCo's arm loads the hand differently (1 mm +x, 6 mm +y); the constant
  // rest offset modelled here is within 7 mm of it
  layout.mocap = {-0.5, 0.6, 0.2};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  r = Read();
  EXPECT_NEAR(r.hand[0], -0.49890, 0.007);
  EXPECT_NEAR(r.hand[1], 0.60584, 0.007);
  EXPECT_NEAR(r.hand[2], 0.19520, 0.002);
}

TEST_F(SimulatorBulletTest, HandTrackingLagMatchesMuJoCo) {
  ASSERT_TRUE(sim_->Build(TableScene()).ok());
  Layout layout;
  layout.mocap = {0, 0.6, 0.2};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  double x0 = Read().hand[0];
  // hold +x for 5 steps: MuJoCo moves 0.6, 2.8, 6.6, 11.9, 18.4 mm
  const double expected[5] = {0.6, 2.8, 6.6, 11.9, 18.4};
  Vec3 mocap = layout.mocap;
  for (int i = 0; i < 5; ++i) {
    mocap[0] += 0.01;
    StepTo(mocap, -1);
    double moved_mm = (Read().hand[0] - x0) * 1000;
    std::printf("[ measured ] +x hold, step %d: %.1f mm (MuJoCo %.1f)\n", i + 1, moved_mm, expected[i]);
    EXPECT_NEAR(moved_mm, expected[i], 0.2 + 0.15 * expected[i]) << "step " << i + 1;
  }
  StepTo(mocap, -1, 10);
  double settled_mm = (Read().hand[0] - x0) * 1000;
  std::printf("[ measured ] 10 steps later: %.1f mm (MuJoCo 42-44)\n", settled_mm);
  EXPECT_GT(settled_mm, 38);  // MuJoCo: about 42-44 mm after 10 more steps
  EXPECT_LT(settled_mm, 47);

  // 30 steps of +y: MuJoCo lags 8.3 cm behind the mocap
  ASSERT_TRUE(sim_->Reset(layout).ok());
  mocap = layout.mocap;
  double y0 = Read().hand[1];
  for (int i = 0; i < 30; ++i) {
    mocap[1] += 0.01;
    StepTo(mocap, -1);
  }
  Readout r = Read();
  double lag = (mocap[1] - layout.mocap[1]) - (r.hand[1] - y0);
  std::printf("[ measured ] 30 steps of +y: lag %.1f cm (MuJoCo 8.3), mean speed %.2f m/s (MuJoCo 0.58)\n",
              lag * 100, (r.hand[1] - y0) / (30 * 0.0125));
  EXPECT_NEAR(lag, 0.083, 0.01);
  EXPECT_NEAR((r.hand[1] - y0) / (30 * 0.0125), 0.58, 0.05);
}

TEST_F(SimulatorBulletTest, FingerClosingTimingMatchesMuJoCo) {
  ASSERT_TRUE(sim_->Build(TableScene()).ok());
  Layout layout;
  ASSERT_TRUE(sim_->Reset(layout).ok());
  EXPECT_NEAR(Openness(Read()), 1.0, 0.01);
  // MuJoCo with grip = 1: 0.88 after 5 steps, 0.59 after 10, 0.29 after 20
  StepTo(layout.mocap, 1, 5);
  double after5 = Openness(Read());
  StepTo(layout.mocap, 1, 5);
  double after10 = Openness(Read());
  StepTo(layout.mocap, 1, 10);
  double after20 = Openness(Read());
  std::printf("[ measured ] gripper openness after 5/10/20 steps: %.3f %.3f %.3f (MuJoCo 0.88 0.59 0.29)\n",
              after5, after10, after20);
  EXPECT_NEAR(after5, 0.88, 0.03);
  EXPECT_NEAR(after10, 0.59, 0.04);
  EXPECT_NEAR(after20, 0.29, 0.02);
  // the closed gap cannot go below the joint ranges: 0.1 - 0.04 - 0.03
  StepTo(layout.mocap, 1, 20);
  EXPECT_NEAR(Openness(Read()), 0.30, 0.01);
  // and it opens again
  StepTo(layout.mocap, -1, 40);
  EXPECT_NEAR(Openness(Read()), 1.0, 0.01);
}

// a door leaf hinged at its left edge; positive angles swing the free edge away from the robot
Scene DoorScene(double upper) {
  Scene scene = TableScene();
  Body leaf;
  leaf.name = "leaf";
  leaf.pose.pos = {-0.1, 0.75, 0.1};
  Joint hinge;
  hinge.name = "door_hinge";
  hinge.type = JointType::kHinge;
  hinge.axis = {0, 0, 1};
  hinge.limited = true;
  hinge.lower = 0;
  hinge.upper = upper;
  hinge.damping = 2;
  leaf.joints.push_back(hinge);
  Geom panel;
  panel.name = "panel";
  panel.type = GeomType::kBox;
  panel.size = {0.1, 0.01, 0.08};
  panel.pose.pos = {0.1, 0, 0};
  leaf.geoms.push_back(panel);
  scene.bodies.push_back(leaf);
  Site tip;
  tip.name = "leaf_tip";
  tip.body = "leaf";
  tip.pos = {0.2, 0, 0};
  scene.sites.push_back(tip);
  return scene;
}

TEST_F(SimulatorBulletTest, HingeDoorIsPushedOpenWithinItsLimits) {
  ASSERT_TRUE(sim_->Build(DoorScene(1.0)).ok());
  Layout layout;
  layout.mocap = {0.05, 0.6, 0.1};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  Readout r = Read();
  ASSERT_EQ(r.joints.size(), 1u);
  EXPECT_NEAR(r.joints[0], 0, 1e-9);
  ASSERT_EQ(r.sites.size(), 1u);
  EXPECT_NEAR(r.sites[0][0], 0.1, 1e-4);
  EXPECT_NEAR(r.sites[0][1], 0.75, 1e-4);
  // push +y through the leaf and far beyond
  Vec3 mocap = layout.mocap;
  double max_angle = 0;
  for (int i = 0; i < 60; ++i) {
    mocap[1] = std::min(mocap[1] + 0.01, 1.0);
    StepTo(mocap, -1);
    max_angle = std::max(max_angle, Read().joints[0]);
  }
  r = Read();
  EXPECT_GT(r.joints[0], 0.5);
  EXPECT_LT(max_angle, 1.0 + 0.02);
  // the tip site swings with the leaf: (0.2 cos q, 0.2 sin q) from the hinge
  EXPECT_NEAR(r.sites[0][0], -0.1 + 0.2 * std::cos(r.joints[0]), 1e-4);
  EXPECT_NEAR(r.sites[0][1], 0.75 + 0.2 * std::sin(r.joints[0]), 1e-4);
  // a layout can open it directly, and it stays put under damping alone
  layout.joint_positions = {{"door_hinge", 0.7}};
  layout.mocap = {0.3, 0.45, 0.3};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  EXPECT_NEAR(Read().joints[0], 0.7, 1e-3);
}

// a button on a slide along -y with a weak spring that holds it at q = 0
Scene ButtonScene() {
  Scene scene = TableScene();
  Body button;
  button.name = "button";
  button.pose.pos = {0, 0.8, 0.1};
  button.mass = 0.01;
  button.inertia = {0.001, 0.001, 0.001};
  Joint slide;
  slide.name = "button_slide";
  slide.type = JointType::kSlide;
  slide.axis = {0, -1, 0};
  slide.limited = true;
  slide.lower = -0.1;
  slide.upper = 0;
  slide.damping = 1;
  slide.armature = 0.001;
  slide.stiffness = 0.5;
  slide.spring_ref = 0.5;
  button.joints.push_back(slide);
  Geom cap;
  cap.name = "cap";
  cap.type = GeomType::kCylinder;
  cap.size = {0.043, 0.011, 0};
  cap.pose.quat = AboutX(M_PI / 2);
  button.geoms.push_back(cap);
  scene.bodies.push_back(button);
  return scene;
}

TEST_F(SimulatorBulletTest, SliderSpringReturnsTheButton) {
  ASSERT_TRUE(sim_->Build(ButtonScene()).ok());
  Layout layout;
  layout.mocap = {0.3, 0.5, 0.3};
  layout.joint_positions = {{"button_slide", -0.06}};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  // the 50 settling steps already let it spring back out
  Readout r = Read();
  ASSERT_EQ(r.joints.size(), 1u);
  EXPECT_GT(r.joints[0], -0.002);
  EXPECT_LT(r.joints[0], 0.002);
  // the body moved along -y as q rose: q = -(y - 0.8)
  EXPECT_NEAR(r.bodies[1].pos[1], 0.8 - r.joints[0], 1e-6);

  // pressing with the hand pushes it in, within the widened range
  ASSERT_TRUE(sim_->Reset(Layout{{}, {}, {}, {0, 0.6, 0.1}}).ok());
  Vec3 mocap = {0, 0.6, 0.1};
  double deepest = 0;
  for (int i = 0; i < 60; ++i) {
    mocap[1] = std::min(mocap[1] + 0.01, 1.0);
    StepTo(mocap, 1);
    deepest = std::min(deepest, Read().joints[0]);
  }
  EXPECT_LT(deepest, -0.06);
  EXPECT_GT(deepest, -0.1 - 0.01);
  // released, it returns
  StepTo({0, 0.45, 0.1}, 1, 80);
  EXPECT_GT(Read().joints[0], -0.005);
}

// a plate on two slides (x then y), as the plate tasks use
TEST_F(SimulatorBulletTest, TwoSlidesMoveAPlateInThePlane) {
  Scene scene = TableScene();
  Body plate;
  plate.name = "plate";
  plate.pose.pos = {0, 0.7, 0.015};
  for (int axis = 0; axis < 2; ++axis) {
    Joint slide;
    slide.name = axis == 0 ? "plate_x" : "plate_y";
    slide.type = JointType::kSlide;
    slide.axis = {axis == 0 ? 1.0 : 0.0, axis == 1 ? 1.0 : 0.0, 0};
    slide.limited = true;
    slide.lower = -0.2;
    slide.upper = 0.2;
    slide.damping = 1;
    plate.joints.push_back(slide);
  }
  Geom box;
  box.name = "plate_geom";
  box.size = {0.05, 0.05, 0.015};
  plate.geoms.push_back(box);
  scene.bodies.push_back(plate);
  ASSERT_TRUE(sim_->Build(scene).ok());
  Layout layout;
  layout.mocap = {-0.3, 0.5, 0.2};
  layout.joint_positions = {{"plate_x", 0.1}, {"plate_y", -0.05}};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  Readout r = Read();
  ASSERT_EQ(r.joints.size(), 2u);
  EXPECT_NEAR(r.joints[0], 0.1, 1e-4);
  EXPECT_NEAR(r.joints[1], -0.05, 1e-4);
  EXPECT_NEAR(r.bodies[1].pos[0], 0.1, 1e-4);
  EXPECT_NEAR(r.bodies[1].pos[1], 0.65, 1e-4);
  // push it -x with the closed fist from its +x side, until the x slide stops at -0.2
  StepTo({0.22, 0.65, 0.05}, 1, 40);
  for (int i = 0; i < 60; ++i) StepTo({0.22 - 0.01 * i, 0.65, 0.05}, 1);
  r = Read();
  EXPECT_NEAR(r.joints[0], -0.2, 0.005);
  EXPECT_NEAR(r.joints[1], -0.05, 0.01);
  EXPECT_NEAR(r.bodies[1].pos[2], 0.015, 1e-3);
}

TEST_F(SimulatorBulletTest, PuckRestsAndIsGraspedAndLifted) {
  Scene scene = TableScene();
  scene.bodies.push_back(Puck({0, 0.6, 0.02}));
  ASSERT_TRUE(sim_->Build(scene).ok());
  Layout layout;
  layout.mocap = {0, 0.6, 0.2};
  layout.body_positions = {{"puck", {0.0, 0.65, 0.02}}};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  Readout r = Read();
  ASSERT_EQ(r.joints.size(), 7u);
  EXPECT_NEAR(r.joints[0], 0.0, 1e-3);
  EXPECT_NEAR(r.joints[1], 0.65, 1e-3);
  EXPECT_NEAR(r.joints[2], 0.02, 1e-3);
  EXPECT_NEAR(std::fabs(r.joints[3]), 1.0, 1e-4);
  // descend around the puck, close, lift
  StepTo({-0.006, 0.65, 0.05}, -1, 40);
  StepTo({-0.006, 0.65, 0.05}, 1, 25);
  // the pads rest on the 4 cm puck: claw centres 4 + 2 x 0.6 cm apart
  EXPECT_NEAR(Openness(Read()), 0.52, 0.02);
  StepTo({-0.006, 0.65, 0.2}, 1, 40);
  r = Read();
  EXPECT_GT(r.joints[2], 0.1) << "the puck was not lifted";
  EXPECT_NEAR(r.joints[1], 0.65, 0.02);
}

TEST_F(SimulatorBulletTest, StepsAreDeterministic) {
  Scene scene = DoorScene(1.2);
  scene.bodies.push_back(Puck({0.2, 0.6, 0.02}));
  auto other = BulletPlugin::Get().Create();
  ASSERT_NE(other, nullptr);
  ASSERT_TRUE(sim_->Build(scene).ok());
  ASSERT_TRUE(other->Build(scene).ok());
  Layout layout;
  layout.mocap = {0.05, 0.55, 0.08};
  auto run = [&](Simulator& sim) {
    EXPECT_TRUE(sim.Reset(layout).ok());
    std::vector<double> trace;
    Vec3 mocap = layout.mocap;
    for (int i = 0; i < 80; ++i) {
      mocap[1] += 0.006;
      mocap[0] += i % 20 < 10 ? 0.004 : -0.004;
      EXPECT_TRUE(sim.Step({mocap, i > 40 ? 1.0 : -1.0}).ok());
      auto r = sim.Read();
      trace.insert(trace.end(), r->hand.begin(), r->hand.end());
      trace.insert(trace.end(), r->joints.begin(), r->joints.end());
    }
    return trace;
  };
  auto a = run(*sim_);
  auto b = run(*other);
  auto c = run(*sim_);  // a second episode on a used world
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
}

TEST_F(SimulatorBulletTest, SaveAndRestoreReproduceTheTrajectory) {
  Scene scene = DoorScene(1.2);
  scene.bodies.push_back(Puck({0.25, 0.6, 0.02}));
  ASSERT_TRUE(sim_->Build(scene).ok());
  Layout layout;
  layout.mocap = {0.05, 0.55, 0.08};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  Vec3 mocap = layout.mocap;
  auto control = [&](int i) {
    mocap[1] += 0.005;
    mocap[0] += i % 20 < 10 ? 0.005 : -0.003;
    return Control{mocap, i % 30 < 15 ? 1.0 : -1.0};
  };
  for (int i = 0; i < 25; ++i) ASSERT_TRUE(sim_->Step(control(i)).ok());
  auto saved = sim_->SaveState();
  ASSERT_TRUE(saved.ok()) << saved.status().ToString();
  EXPECT_EQ(saved->backend, "bullet");
  Vec3 saved_mocap = mocap;
  auto trace = [&](Simulator& sim) {
    std::vector<double> out;
    for (int i = 25; i < 70; ++i) {
      EXPECT_TRUE(sim.Step(control(i)).ok());
      auto r = sim.Read();
      out.insert(out.end(), r->hand.begin(), r->hand.end());
      out.insert(out.end(), r->right_tip.begin(), r->right_tip.end());
      out.insert(out.end(), r->joints.begin(), r->joints.end());
      out.push_back(r->time);
    }
    return out;
  };
  auto original = trace(*sim_);
  // same instance
  ASSERT_TRUE(sim_->RestoreState(*saved).ok());
  mocap = saved_mocap;
  EXPECT_EQ(trace(*sim_), original);
  // a fresh instance of the same scene
  auto other = BulletPlugin::Get().Create();
  ASSERT_TRUE(other->Build(scene).ok());
  ASSERT_TRUE(other->RestoreState(*saved).ok());
  mocap = saved_mocap;
  EXPECT_EQ(trace(*other), original);

  // states of other backends or other scenes are refused
  SimState foreign = *saved;
  foreign.backend = "mujoco";
  EXPECT_THAT(sim_->RestoreState(foreign).message(), HasSubstr("backend 'mujoco'"));
  SimState truncated = *saved;
  truncated.values.pop_back();
  EXPECT_EQ(sim_->RestoreState(truncated).code(), StatusCode::kInvalidArgument);
}

// with history_free_steps every control step starts without contact caches, so saving a
// state in the middle does not perturb the run (by default SaveState drops them once)
TEST_F(SimulatorBulletTest, HistoryFreeStepsMakeSavingSideEffectFree) {
  auto sim = BulletPlugin::Get().Create("history_free_steps = true");
  ASSERT_NE(sim, nullptr) << BulletPlugin::Get().error();
  Scene scene = DoorScene(1.2);
  scene.bodies.push_back(Puck({0.25, 0.6, 0.02}));
  ASSERT_TRUE(sim->Build(scene).ok());
  Layout layout;
  layout.mocap = {0.05, 0.55, 0.08};
  auto run = [&](bool save_midway) {
    EXPECT_TRUE(sim->Reset(layout).ok());
    std::vector<double> out;
    Vec3 mocap = layout.mocap;
    for (int i = 0; i < 60; ++i) {
      mocap[1] += 0.005;
      mocap[0] += i % 20 < 10 ? 0.005 : -0.003;
      EXPECT_TRUE(sim->Step({mocap, i % 30 < 15 ? 1.0 : -1.0}).ok());
      if (save_midway && i == 25) {
        EXPECT_TRUE(sim->SaveState().ok());
      }
      auto r = sim->Read();
      out.insert(out.end(), r->joints.begin(), r->joints.end());
      out.insert(out.end(), r->hand.begin(), r->hand.end());
    }
    return out;
  };
  EXPECT_EQ(run(false), run(true));
}

TEST_F(SimulatorBulletTest, RejectsNonFiniteControlAndStepBeforeReset) {
  ASSERT_TRUE(sim_->Build(TableScene()).ok());
  Status before = sim_->Step({{0, 0.6, 0.2}, 0});
  EXPECT_EQ(before.code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(before.message(), HasSubstr("before Reset"));
  ASSERT_TRUE(sim_->Reset(Layout{}).ok());
  Status nan = sim_->Step({{0, std::nan(""), 0.2}, 0});
  EXPECT_EQ(nan.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(nan.message(), HasSubstr("non-finite"));
  EXPECT_EQ(sim_->Step({{0, 0.6, 0.2}, INFINITY}).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(sim_->Step({{0, 0.6, 0.2}, 0}).ok());
}

TEST_F(SimulatorBulletTest, BuildAndResetNameWhatIsWrong) {
  auto fresh = BulletPlugin::Get().Create();
  EXPECT_EQ(fresh->Reset(Layout{}).code(), StatusCode::kFailedPrecondition);
  Scene scene = TableScene();
  Body orphan;
  orphan.name = "orphan";
  orphan.parent = "nowhere";
  scene.bodies.push_back(orphan);
  Status s = sim_->Build(scene);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("'nowhere'"));
  Scene bad = TableScene();
  bad.bodies[0].geoms[0].size = {0.1, 0, 0.1};
  EXPECT_THAT(sim_->Build(bad).message(), HasSubstr("table_top"));
  ASSERT_TRUE(sim_->Build(DoorScene(1.0)).ok());
  Layout layout;
  layout.joint_positions = {{"no_such_joint", 0.1}};
  EXPECT_THAT(sim_->Reset(layout).message(), HasSubstr("no_such_joint"));
}

TEST_F(SimulatorBulletTest, RendersTheSceneAtTheSimulatedPoses) {
  Scene scene = DoorScene(1.0);
  scene.sites[0].radius = 0.03;
  ASSERT_TRUE(sim_->Build(scene).ok());
  Camera camera;
  camera.width = 96;
  camera.height = 64;
  EXPECT_EQ(sim_->Render(camera).status().code(), StatusCode::kFailedPrecondition);
  Layout layout;
  layout.mocap = {0.05, 0.6, 0.15};
  ASSERT_TRUE(sim_->Reset(layout).ok());
  auto first = sim_->Render(camera);
  if (first.status().code() == StatusCode::kUnavailable) GTEST_SKIP() << first.status().ToString();
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(first->width, 96);
  EXPECT_EQ(first->height, 64);
  EXPECT_EQ(first->channels, 3);
  ASSERT_EQ(first->pixels.size(), 96u * 64u * 3u);
  int lo = 255, hi = 0;
  for (uint8_t p : first->pixels) {
    lo = std::min<int>(lo, p);
    hi = std::max<int>(hi, p);
  }
  EXPECT_GT(hi - lo, 50) << "a flat frame";
  // the same state renders the same frame; a moved hand and door render a different one
  auto again = sim_->Render(camera);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->pixels, first->pixels);
  Vec3 mocap = layout.mocap;
  for (int i = 0; i < 40; ++i) {
    mocap[1] = std::min(mocap[1] + 0.01, 0.95);
    StepTo(mocap, 1);
  }
  auto moved = sim_->Render(camera);
  ASSERT_TRUE(moved.ok());
  EXPECT_NE(moved->pixels, first->pixels);
  camera.width = 0;
  EXPECT_EQ(sim_->Render(camera).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(SimulatorBulletTest, ConfigIsValidated) {
  EXPECT_EQ(BulletPlugin::Get().Create("solver_iterations = 0"), nullptr);
  EXPECT_THAT(BulletPlugin::Get().error(), HasSubstr("solver_iterations"));
  EXPECT_NE(BulletPlugin::Get().Create("solver_iterations = 50\ncollision_margin = 0.002"), nullptr);
}

}  // namespace
}  // namespace demogen
