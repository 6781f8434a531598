// The Simulator conformance suite, run on every simulator plugin: every shipped task builds,
// reset/step are deterministic under a seed, observations have MetaWorld's shape and bounds,
// state save/restore round-trips, renders have the requested size, bad calls are errors.
#include <cmath>
#include <filesystem>

#include <gmock/gmock.h>

#include "demogen/core/paths.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/simulator.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/testkit/conformance.h"

namespace demogen::testkit {
namespace {

using core::tasks::TaskEnv;
using core::tasks::TaskSuite;
using ::testing::HasSubstr;

const TaskSuite& Suite() {
  static const TaskSuite* suite = [] {
    auto loaded = TaskSuite::Load((std::filesystem::path(core::ConfigsDir()) / "tasks").string());
    if (!loaded.ok()) {
      ADD_FAILURE() << loaded.status().ToString();
      return new TaskSuite();
    }
    return new TaskSuite(std::move(*loaded));
  }();
  return *suite;
}

// a fixed, seed-free action sequence that moves the hand around and works the gripper
std::vector<double> ActionAt(int t) {
  return {std::sin(0.11 * t), std::cos(0.07 * t), 0.5 * std::sin(0.05 * t), t % 40 < 20 ? 1.0 : -1.0};
}

class SimulatorConformance : public ::testing::TestWithParam<PluginTarget> {
 protected:
  std::shared_ptr<Simulator> Make() {
    auto made = Create<Simulator>(GetParam());
    EXPECT_TRUE(made.ok()) << made.status().ToString();
    return made.ok() ? *made : nullptr;
  }
};

TEST_P(SimulatorConformance, BuildsAndResetsEveryShippedTask) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  ASSERT_FALSE(Suite().TaskNames().empty());
  for (const std::string& name : Suite().TaskNames()) {
    auto task = Suite().Find(name);
    ASSERT_TRUE(task.ok());
    auto env = TaskEnv::Create(*sim, **task);
    ASSERT_TRUE(env.ok()) << "contract (demogen/simulator.h): every scene of the suite builds; " << name << ": "
                          << env.status().ToString();
    auto obs = env->Reset(7);
    ASSERT_TRUE(obs.ok()) << "contract (demogen/simulator.h): a built scene resets; " << name << ": "
                          << obs.status().ToString();
  }
}

TEST_P(SimulatorConformance, ResetAndStepAreDeterministicUnderASeed) {
  auto a = Make();
  auto b = Make();
  ASSERT_TRUE(a && b);
  for (const char* name : {"door-open", "push"}) {
    auto task = Suite().Find(name);
    ASSERT_TRUE(task.ok()) << task.status().ToString();
    auto ea = TaskEnv::Create(*a, **task);
    auto eb = TaskEnv::Create(*b, **task);
    ASSERT_TRUE(ea.ok() && eb.ok());
    auto oa = ea->Reset(3);
    auto ob = eb->Reset(3);
    ASSERT_TRUE(oa.ok() && ob.ok());
    EXPECT_EQ(*oa, *ob) << "contract (demogen/simulator.h, Determinism): two instances reset with one layout differ; "
                        << name;
    for (int t = 0; t < 60; ++t) {
      auto sa = ea->Step(ActionAt(t));
      auto sb = eb->Step(ActionAt(t));
      ASSERT_TRUE(sa.ok() && sb.ok());
      ASSERT_EQ(sa->observation, sb->observation)
          << "contract (demogen/simulator.h, Determinism): the same steps gave different observations; " << name
          << " at step " << t;
    }
    // a different seed gives a different layout
    auto oc = ea->Reset(4);
    ASSERT_TRUE(oc.ok());
    EXPECT_NE(*oa, *oc) << name << ": seeds 3 and 4 gave the same start";
  }
}

TEST_P(SimulatorConformance, ObservationsHaveMetaWorldShapeAndBounds) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  auto task = Suite().Find("reach");
  ASSERT_TRUE(task.ok());
  auto env = TaskEnv::Create(*sim, **task);
  ASSERT_TRUE(env.ok());
  auto obs = env->Reset(1);
  ASSERT_TRUE(obs.ok());
  ASSERT_EQ(obs->size(), 39u);
  for (int t = 0; t < 100; ++t) {
    auto step = env->Step(ActionAt(t));
    ASSERT_TRUE(step.ok()) << step.status().ToString();
    const auto& o = step->observation;
    ASSERT_EQ(o.size(), 39u);
    for (double v : o) ASSERT_TRUE(std::isfinite(v));
    // hand inside MetaWorld's observation bounds, gripper openness in [0, 1]
    EXPECT_GE(o[0], -0.525); EXPECT_LE(o[0], 0.525);
    EXPECT_GE(o[1], 0.348);  EXPECT_LE(o[1], 1.025);
    EXPECT_GE(o[2], -0.0525); EXPECT_LE(o[2], 0.7);
    EXPECT_GE(o[3], 0.0); EXPECT_LE(o[3], 1.0);
    for (int i = 11; i < 18; ++i) EXPECT_EQ(o[i], 0.0) << "second object slot must be zero";
  }
}

TEST_P(SimulatorConformance, SaveAndRestoreStateRoundTrips) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  auto task = Suite().Find("drawer-open");
  ASSERT_TRUE(task.ok());
  auto env = TaskEnv::Create(*sim, **task);
  ASSERT_TRUE(env.ok());
  ASSERT_TRUE(env->Reset(5).ok());
  Control hold{{0.0, 0.6, 0.2}, -1};
  for (int t = 0; t < 20; ++t) ASSERT_TRUE(sim->Step({{0.01 * t, 0.6, 0.2 - 0.005 * t}, t % 2 ? 1.0 : -1.0}).ok());
  auto saved = sim->SaveState();
  ASSERT_TRUE(saved.ok()) << saved.status().ToString();
  std::vector<Readout> first;
  for (int t = 0; t < 20; ++t) {
    ASSERT_TRUE(sim->Step(hold).ok());
    first.push_back(*sim->Read());
  }
  ASSERT_TRUE(sim->RestoreState(*saved).ok());
  for (int t = 0; t < 20; ++t) {
    ASSERT_TRUE(sim->Step(hold).ok());
    auto r = sim->Read();
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->hand, first[t].hand)
        << "contract (demogen/simulator.h, SaveState): Step after RestoreState did not continue as before, step " << t;
    EXPECT_EQ(r->joints, first[t].joints) << "step " << t;
    EXPECT_EQ(r->sites, first[t].sites) << "step " << t;
  }
  SimState foreign = *saved;
  foreign.backend = "some-other-backend";
  EXPECT_FALSE(sim->RestoreState(foreign).ok())
      << "contract (demogen/simulator.h, SaveState): a state saved by another backend must be refused";
}

TEST_P(SimulatorConformance, RendersTheRequestedSize) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  auto task = Suite().Find("button-press");
  ASSERT_TRUE(task.ok());
  auto env = TaskEnv::Create(*sim, **task);
  ASSERT_TRUE(env.ok());
  ASSERT_TRUE(env->Reset(0).ok());
  for (auto [w, h] : {std::pair{64, 48}, std::pair{128, 128}}) {
    Camera camera;
    camera.width = w;
    camera.height = h;
    auto image = sim->Render(camera);
    ASSERT_TRUE(image.ok()) << image.status().ToString();
    EXPECT_EQ(image->width, w);
    EXPECT_EQ(image->height, h);
    ASSERT_EQ(image->pixels.size(), static_cast<size_t>(w * h * 3));
    bool varied = false;
    for (size_t i = 3; i < image->pixels.size() && !varied; ++i) varied = image->pixels[i] != image->pixels[i % 3];
    EXPECT_TRUE(varied) << "a " << w << "x" << h << " frame of one colour";
  }
}

TEST_P(SimulatorConformance, BadCallsAreErrorsNotCrashes) {
  auto sim = Make();
  ASSERT_TRUE(sim);
  Status early = sim->Step({{0, 0.6, 0.2}, 0});
  EXPECT_EQ(early.code(), StatusCode::kFailedPrecondition)
      << "contract (demogen/simulator.h, States): Step before Reset is FAILED_PRECONDITION; got " << early.ToString();
  auto task = Suite().Find("reach");
  ASSERT_TRUE(task.ok()) << task.status().ToString();
  auto env = TaskEnv::Create(*sim, **task);
  ASSERT_TRUE(env.ok());
  ASSERT_TRUE(env->Reset(0).ok());
  Status nan = sim->Step({{NAN, 0.6, 0.2}, 0});
  EXPECT_EQ(nan.code(), StatusCode::kInvalidArgument)
      << "contract (demogen/simulator.h): a non-finite control is INVALID_ARGUMENT; got " << nan.ToString();
  Scene broken;
  Body orphan;
  orphan.name = "orphan";
  orphan.parent = "no-such-parent";
  broken.bodies.push_back(orphan);
  Status built = sim->Build(broken);
  EXPECT_FALSE(built.ok());
}

INSTANTIATE_TEST_SUITE_P(Plugins, SimulatorConformance, ::testing::ValuesIn(TargetsOfKind("simulator")), TargetName());
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SimulatorConformance);

}  // namespace
}  // namespace demogen::testkit
