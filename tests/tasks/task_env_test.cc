// TaskEnv and Expert without physics: a recording test double stands in for the simulator, so
// the observation layout, action handling, mocap clipping, horizon and expert phases can be
// checked exactly.
#include "demogen/kinematics.h"
#include "demogen/core/tasks/task_env.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "demogen/core/tasks/expert.h"
#include "demogen/core/tasks/task_suite.h"

namespace demogen::core::tasks {
namespace {

using ::testing::HasSubstr;

// the hand follows the mocap exactly; every site sits at a fixed offset from its body index
class RecordingSimulator final : public Simulator {
 public:
  Status Build(const Scene& scene) override {
    scene_ = scene;
    built_ = true;
    return OkStatus();
  }
  Status Reset(const Layout& layout) override {
    if (!built_) return FailedPreconditionError("not built");
    layout_ = layout;
    hand_ = layout.mocap;
    resets_++;
    return OkStatus();
  }
  Status Step(const Control& control) override {
    controls.push_back(control);
    hand_ = control.mocap;
    return OkStatus();
  }
  Expected<Readout> Read() const override {
    Readout r;
    r.hand = hand_;
    r.right_tip = {hand_[0], hand_[1] - 0.02, hand_[2] - 0.045};
    r.left_tip = {hand_[0], hand_[1] + 0.02, hand_[2] - 0.045};
    for (size_t i = 0; i < scene_.sites.size(); ++i) r.sites.push_back({0.1 * i, 0.5, 0.01 * i});
    for (size_t i = 0; i < scene_.bodies.size(); ++i) {
      Pose p;
      p.quat = {std::cos(0.1), 0, 0, std::sin(0.1)};
      r.bodies.push_back(p);
    }
    return r;
  }
  Expected<Image> Render(const Camera&) override { return UnimplementedError("no renderer in this test double"); }
  Expected<SimState> SaveState() const override { return UnimplementedError("no state in this test double"); }
  Status RestoreState(const SimState&) override { return UnimplementedError("no state in this test double"); }

  std::vector<Control> controls;
  Layout layout_;
  Scene scene_;
  int resets_ = 0;

 private:
  bool built_ = false;
  Vec3 hand_{0, 0, 0};
};

class TaskEnvTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto loaded = TaskSuite::Load(DEMOGEN_SOURCE_DIR "/configs/tasks");
    ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
    suite_ = new TaskSuite(std::move(*loaded));
  }
  static void TearDownTestSuite() { delete suite_; }
  static TaskSuite* suite_;
};
TaskSuite* TaskEnvTest::suite_ = nullptr;

TEST_F(TaskEnvTest, ResetObservationLayout) {
  const TaskDefinition& task = **suite_->Find("door-open");
  RecordingSimulator sim;
  auto env = TaskEnv::Create(sim, task);
  ASSERT_TRUE(env.ok()) << env.status().ToString();
  auto obs = env->Reset(3);
  ASSERT_TRUE(obs.ok()) << obs.status().ToString();
  ASSERT_EQ(obs->size(), 39u);
  // hand at the start, openness from the fingertips (0.04 apart -> 0.4)
  EXPECT_EQ((*obs)[0], 0.0);
  EXPECT_EQ((*obs)[1], 0.6);
  EXPECT_EQ((*obs)[2], 0.2);
  EXPECT_NEAR((*obs)[3], 0.4, 1e-12);
  // the observation site of the test double: index i -> (0.1 i, 0.5, 0.01 i)
  size_t site = 0;
  for (size_t i = 0; i < env->scene().sites.size(); ++i) if (env->scene().sites[i].name == "handle") site = i;
  EXPECT_NEAR((*obs)[4], 0.1 * site, 1e-12);
  EXPECT_NEAR((*obs)[6], 0.01 * site, 1e-12);
  // door-open's quaternion: (body quat * q0) written as (x, y, z, w)
  double n = 0;
  for (int i = 7; i < 11; ++i) n += (*obs)[i] * (*obs)[i];
  EXPECT_NEAR(n, 1, 1e-9);
  // second object zeros, previous frame = current frame, goal last
  for (int i = 11; i < 18; ++i) EXPECT_EQ((*obs)[i], 0.0) << i;
  for (int i = 0; i < 18; ++i) EXPECT_EQ((*obs)[18 + i], (*obs)[i]) << i;
  EXPECT_EQ((*obs)[36], env->episode().goal[0]);
  EXPECT_EQ((*obs)[38], env->episode().goal[2]);
  // the simulator got the sampled layout with the goal marker
  EXPECT_EQ(sim.layout_.mocap, (Vec3{0, 0.6, 0.2}));
  ASSERT_EQ(sim.layout_.site_positions.size(), 1u);
  EXPECT_EQ(sim.layout_.site_positions[0].first, "goal");
}

TEST_F(TaskEnvTest, StepMovesTheMocapAndClipsIt) {
  const TaskDefinition& task = **suite_->Find("reach");
  RecordingSimulator sim;
  auto env = TaskEnv::Create(sim, task);
  ASSERT_TRUE(env.ok());
  ASSERT_TRUE(env->Reset(0).ok());
  auto r = env->Step({0.5, -3.0, 0.2, 7.0});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(sim.controls.size(), 1u);
  EXPECT_NEAR(sim.controls[0].mocap[0], 0.005, 1e-12);
  EXPECT_NEAR(sim.controls[0].mocap[1], 0.59, 1e-12);  // -3 clipped to -1
  EXPECT_NEAR(sim.controls[0].mocap[2], 0.202, 1e-12);
  EXPECT_EQ(sim.controls[0].grip, 1.0);
  EXPECT_EQ(r->step, 1);
  // previous frame holds the reset frame
  EXPECT_EQ(r->observation[18 + 1], 0.6);
  EXPECT_NEAR(r->observation[1], 0.59, 1e-12);
  // the mocap box stops it at y = 0.40
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(env->Step({0, -1, 0, 0}).ok());
  EXPECT_NEAR(env->mocap()[1], 0.40, 1e-12);
  // reward is the negative success distance
  auto last = env->Step({0, 0, 0, 0});
  EXPECT_DOUBLE_EQ(last->reward, -last->success_distance);
}

TEST_F(TaskEnvTest, BadActionsAreRejected) {
  const TaskDefinition& task = **suite_->Find("push");
  RecordingSimulator sim;
  auto env = TaskEnv::Create(sim, task);
  ASSERT_TRUE(env.ok());
  auto before = env->Step({0, 0, 0, 0});
  EXPECT_EQ(before.status().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(env->Reset(1).ok());
  auto short_action = env->Step({0, 0, 0});
  EXPECT_EQ(short_action.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(short_action.status().message(), HasSubstr("expected 4"));
  auto nan = env->Step({0, std::numeric_limits<double>::quiet_NaN(), 0, 0});
  EXPECT_EQ(nan.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(nan.status().message(), HasSubstr("action[1]"));
  auto inf = env->Step({0, 0, 0, std::numeric_limits<double>::infinity()});
  EXPECT_EQ(inf.status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(sim.controls.empty());
}

TEST_F(TaskEnvTest, SteppingPastTheHorizonIsOutOfRange) {
  const TaskDefinition& task = **suite_->Find("window-open");
  RecordingSimulator sim;
  auto env = TaskEnv::Create(sim, task);
  ASSERT_TRUE(env.ok());
  ASSERT_TRUE(env->Reset(2).ok());
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(env->Step({0, 0, 0, 0}).ok()) << i;
  auto over = env->Step({0, 0, 0, 0});
  EXPECT_EQ(over.status().code(), StatusCode::kOutOfRange);
  EXPECT_THAT(over.status().message(), HasSubstr("horizon 500"));
  ASSERT_TRUE(env->Reset(2).ok());
  EXPECT_TRUE(env->Step({0, 0, 0, 0}).ok());
}

TEST_F(TaskEnvTest, ZeroQuaternionsAndOpenness) {
  const TaskDefinition& task = **suite_->Find("window-close");
  RecordingSimulator sim;
  auto env = TaskEnv::Create(sim, task);
  ASSERT_TRUE(env.ok());
  auto obs = env->Reset(0);
  for (int i = 7; i < 11; ++i) EXPECT_EQ((*obs)[i], 0.0);
  EXPECT_DOUBLE_EQ(GripperOpenness({0, 0.55, 0}, {0, 0.65, 0}), 1.0);
  EXPECT_NEAR(GripperOpenness({0, 0.6, 0}, {0, 0.62, 0}), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(GripperOpenness({0, 0.5, 0}, {0, 0.7, 0}), 1.0);
}

// the expert is stateless: the phase comes from the observation alone
std::vector<double> Observation(const Vec3& hand, const Vec3& obj, const Vec3& goal) {
  std::vector<double> obs(39, 0.0);
  for (size_t i = 0; i < 3; ++i) {
    obs[i] = hand[i];
    obs[4 + i] = obj[i];
    obs[36 + i] = goal[i];
  }
  obs[3] = 1;
  return obs;
}

TEST_F(TaskEnvTest, ExpertPhasesFollowTheObservation) {
  const TaskDefinition& task = **suite_->Find("plate-slide");
  Expert expert(task);
  // far away in xy: hover above P = obj + (0, -0.055, 0.03)
  auto far = Observation({0, 0.4, 0.2}, {0, 0.6, 0.015}, {0.05, 0.87, 0});
  EXPECT_EQ(*expert.Phase(far), 0);
  auto a = expert.Act(far);
  ASSERT_TRUE(a.ok());
  EXPECT_NEAR((*a)[1], std::clamp(10 * (0.545 - 0.4), -1.0, 1.0), 1e-12);
  EXPECT_NEAR((*a)[2], 10 * (0.145 - 0.2), 1e-12);
  EXPECT_EQ((*a)[3], -1);
  // above P: descend
  auto above = Observation({0, 0.545, 0.145}, {0, 0.6, 0.015}, {0.05, 0.87, 0});
  EXPECT_EQ(*expert.Phase(above), 1);
  // at P: drag toward (goal.x, 0.9, P.z), read from obs[-3:]
  auto at = Observation({0, 0.545, 0.05}, {0, 0.6, 0.015}, {0.05, 0.87, 0});
  EXPECT_EQ(*expert.Phase(at), 2);
  auto drag = expert.Act(at);
  EXPECT_NEAR((*drag)[0], 10 * 0.05, 1e-12);
  EXPECT_NEAR((*drag)[1], 1.0, 1e-12);
  EXPECT_NEAR((*drag)[2], 10 * (0.045 - 0.05), 1e-12);
  EXPECT_FALSE(expert.Act(std::vector<double>(38, 0.0)).ok());
}

TEST_F(TaskEnvTest, PushGripDependsOnTheObservation) {
  const TaskDefinition& task = **suite_->Find("push");
  Expert expert(task);
  EXPECT_EQ((*expert.Act(Observation({0.3, 0.6, 0.2}, {0, 0.6, 0.02}, {0, 0.85, 0.02})))[3], 0);
  EXPECT_EQ((*expert.Act(Observation({0, 0.6, 0.05}, {0, 0.6, 0.02}, {0, 0.85, 0.02})))[3], 1.0);
}

TEST_F(TaskEnvTest, EpsilonGreedyIsSeededAndMixes) {
  const TaskDefinition& task = **suite_->Find("reach");
  auto obs = Observation({0, 0.6, 0.2}, {0, 0.6, 0.02}, {0.05, 0.85, 0.2});
  std::vector<double> clean = *Expert(task).Act(obs);
  EpsilonGreedyExpert a(task, 0.1, 42), b(task, 0.1, 42), never(task, 0.0, 42), always(task, 1.0, 7);
  int replaced = 0;
  for (int i = 0; i < 2000; ++i) {
    auto x = *a.Act(obs);
    EXPECT_EQ(x, *b.Act(obs));
    EXPECT_EQ(*never.Act(obs), clean);
    if (x != clean) ++replaced;
    std::vector<double> random_action = *always.Act(obs);
    for (double v : random_action) {
      EXPECT_GE(v, -1.0);
      EXPECT_LT(v, 1.0);
    }
  }
  EXPECT_GT(replaced, 140);
  EXPECT_LT(replaced, 260);
}

TEST_F(TaskEnvTest, HeldNoiseKeepsEachRandomActionForItsSteps) {
  const TaskDefinition& task = **suite_->Find("reach");
  auto obs = Observation({0, 0.6, 0.2}, {0, 0.6, 0.02}, {0.05, 0.85, 0.2});
  std::vector<double> clean = *Expert(task).Act(obs);
  // hold 1 is the one-step noise, draw for draw
  EpsilonGreedyExpert one_step(task, 0.1, 42), held_one(task, 0.1, 42, 1);
  for (int i = 0; i < 500; ++i) EXPECT_EQ(*one_step.Act(obs), *held_one.Act(obs));
  // always noisy, held 5: runs of exactly 5 equal random actions, then a new draw
  EpsilonGreedyExpert always(task, 1.0, 7, 5);
  std::vector<std::vector<double>> actions;
  for (int i = 0; i < 50; ++i) actions.push_back(*always.Act(obs));
  for (int i = 0; i < 50; ++i) {
    EXPECT_NE(actions[i], clean);
    if (i % 5 != 0) {
      EXPECT_EQ(actions[i], actions[i - 1]) << "step " << i;
    } else if (i > 0) {
      EXPECT_NE(actions[i], actions[i - 1]) << "step " << i;
    }
  }
  // sometimes noisy, held 10: the expert resumes after a hold, and about
  // 10 e / (10 e + 1 - e) of the steps are noise
  EpsilonGreedyExpert some(task, 0.08, 11, 10);
  int noisy = 0, run = 0, longest = 0;
  for (int i = 0; i < 4000; ++i) {
    const bool is_noise = *some.Act(obs) != clean;
    noisy += is_noise;
    run = is_noise ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  EXPECT_GT(noisy, 0.40 * 4000);
  EXPECT_LT(noisy, 0.54 * 4000);
  EXPECT_GE(longest, 20);  // two holds back to back happen
}

}  // namespace
}  // namespace demogen::core::tasks
