// The PolicyLearner conformance suite: what can be checked of any policy learner on two tiny
// synthetic episodes (learning_data.h: 39-D states, 4-D actions, 128x128 frames).
//
// A learner is created and destroyed; Train on the episodes returns a Status, never an
// escaped exception (an empty source is an error); it stops promptly when the monitor asks
// (OK, at most one more report, within 10 s) and keeps a usable state; Act before Train or
// Load is an error; after Train, Act gives 4 finite values in [-1, 1]; Save then Load into a
// new instance gives the same actions for the same observations (exactly the same within
// 1e-6 when the plugin declares DEMOGEN_PLUGIN_FLAG_DETERMINISTIC); Load of a missing path or
// of a garbage file is an error naming the path. Observations carry the episode's frame under
// "agentview", so image policies can be checked too; the test config (--config) should make
// training short (an epoch or a few steps).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <unistd.h>

#include <gmock/gmock.h>

#include "demogen/policy_learner.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/testkit/conformance.h"
#include "learning_data.h"

namespace demogen::testkit {
namespace {

namespace fs = std::filesystem;
using internal::CountingMonitor;
using ::testing::AnyOf;
using ::testing::HasSubstr;
using ::testing::Not;

void ExpectNotThrown(const Status& s, const char* call) {
  if (s.ok()) return;
  EXPECT_THAT(s.message(), Not(AnyOf(HasSubstr(" threw an exception"), HasSubstr(" threw a non-standard exception"))))
      << call << " let an exception escape: " << s.ToString();
}

// the observation of step t of an episode, with its frame
Observation ObservationOf(const Episode& e, size_t t) {
  Observation o;
  o.state = e.states[t];
  o.images.emplace(internal::kCamera, e.video.frames[t]);
  return o;
}

::testing::AssertionResult IsValidAction(const Expected<Action>& a) {
  if (!a.ok()) return ::testing::AssertionFailure() << a.status().ToString();
  if (a->size() != 4) return ::testing::AssertionFailure() << "a " << a->size() << "-D action, not 4-D";
  for (size_t i = 0; i < 4; ++i) {
    const double v = (*a)[i];
    if (!std::isfinite(v) || v < -1.0 || v > 1.0) {
      return ::testing::AssertionFailure() << "action[" << i << "] = " << v << " is not a finite value in [-1, 1]";
    }
  }
  return ::testing::AssertionSuccess();
}

class PolicyLearnerConformance : public ::testing::TestWithParam<PluginTarget> {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    scratch_ = fs::temp_directory_path() /
               ("demogen-policy-suite-" + GetParam().TestName() + "-" + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
    episodes_ = internal::SyntheticEpisodes();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch_, ec);
  }
  std::shared_ptr<PolicyLearner> Make() {
    auto made = Create<PolicyLearner>(GetParam());
    EXPECT_TRUE(made.ok()) << made.status().ToString();
    return made.ok() ? *made : nullptr;
  }
  // a learner trained on the synthetic episodes (validation: the second one)
  std::shared_ptr<PolicyLearner> Trained() {
    auto learner = Make();
    if (!learner) return nullptr;
    CountingMonitor monitor;
    EpisodeList validation({episodes_.episodes()[1]});
    Status s = learner->Train(episodes_, &validation, monitor);
    EXPECT_TRUE(s.ok()) << "Train: " << s.ToString();
    return s.ok() ? learner : nullptr;
  }
  bool Deterministic() const { return (GetParam().info->flags & DEMOGEN_PLUGIN_FLAG_DETERMINISTIC) != 0; }

  fs::path scratch_;
  EpisodeList episodes_;
};

TEST_P(PolicyLearnerConformance, CreatesAndDestroys) {
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(Make()) << "create #" << i;
}

TEST_P(PolicyLearnerConformance, TrainsOnTinyEpisodesAndReports) {
  auto learner = Make();
  ASSERT_TRUE(learner);
  CountingMonitor monitor;
  Status s = learner->Train(episodes_, nullptr, monitor);
  ExpectNotThrown(s, "Train");
  ASSERT_TRUE(s.ok())
      << "contract (demogen/policy_learner.h, Train): Train on episodes with what the kind needs succeeds; got "
      << s.ToString();
  EXPECT_GT(monitor.reports(), 0) << "Train never reported progress to the monitor";
}

TEST_P(PolicyLearnerConformance, TrainOnNoEpisodesIsAnError) {
  auto learner = Make();
  ASSERT_TRUE(learner);
  CountingMonitor monitor;
  EpisodeList empty;
  Status s = learner->Train(empty, nullptr, monitor);
  EXPECT_FALSE(s.ok()) << "Train on an empty source succeeded";
  ExpectNotThrown(s, "Train(empty)");
}

TEST_P(PolicyLearnerConformance, StopsPromptlyWhenAsked) {
  auto learner = Make();
  ASSERT_TRUE(learner);
  CountingMonitor monitor(/*stop_after=*/1);
  Status s = learner->Train(episodes_, nullptr, monitor);
  ExpectNotThrown(s, "Train");
  ASSERT_TRUE(s.ok()) << "Train must return OK when the monitor asks to stop: " << s.ToString();
  if (monitor.reports() > 0) {
    EXPECT_TRUE(monitor.stopped()) << "Train reported but never asked StopRequested() afterwards";
    EXPECT_LE(monitor.reports_after_stop(), 1) << "Train went on reporting after StopRequested() said true";
    EXPECT_LT(monitor.seconds_since_stop(), 10.0) << "Train took more than 10 s to return after the stop";
    // the state kept so far is usable
    ASSERT_TRUE(learner->BeginEpisode(episodes_.episodes()[0].task.instruction).ok());
    EXPECT_TRUE(IsValidAction(learner->Act(ObservationOf(episodes_.episodes()[0], 0))));
  }
}

TEST_P(PolicyLearnerConformance, ActBeforeTrainOrLoadIsAnError) {
  auto learner = Make();
  ASSERT_TRUE(learner);
  Status begun = learner->BeginEpisode(episodes_.episodes()[0].task.instruction);
  ExpectNotThrown(begun, "BeginEpisode");
  auto a = learner->Act(ObservationOf(episodes_.episodes()[0], 0));
  EXPECT_FALSE(a.ok())
      << "contract (demogen/policy_learner.h, Lifetime): Act before Train or Load is an error; it returned an action";
  ExpectNotThrown(a.status(), "Act");
}

TEST_P(PolicyLearnerConformance, ActsWithFiniteBoundedActionsAfterTraining) {
  auto learner = Trained();
  ASSERT_TRUE(learner);
  for (const Episode& e : episodes_.episodes()) {
    ASSERT_TRUE(learner->BeginEpisode(e.task.instruction).ok());
    for (size_t t = 0; t < e.states.size(); t += 3) {
      EXPECT_TRUE(IsValidAction(learner->Act(ObservationOf(e, t)))) << e.task.name << " step " << t;
    }
  }
}

TEST_P(PolicyLearnerConformance, SaveThenLoadGivesTheSameActions) {
  auto learner = Trained();
  ASSERT_TRUE(learner);
  const std::string path = (scratch_ / "checkpoint").string();
  Status saved = learner->Save(path);
  ASSERT_TRUE(saved.ok())
      << "contract (demogen/policy_learner.h, Save): Save after Train creates the checkpoint path; got "
      << saved.ToString();
  ASSERT_TRUE(fs::exists(path)) << "Save wrote nothing at " << path;
  auto loaded = Make();
  ASSERT_TRUE(loaded);
  Status s = loaded->Load(path);
  ASSERT_TRUE(s.ok())
      << "contract (demogen/policy_learner.h, Load): Load reads what Save wrote; got " << s.ToString();
  for (const Episode& e : episodes_.episodes()) {
    ASSERT_TRUE(learner->BeginEpisode(e.task.instruction).ok());
    ASSERT_TRUE(loaded->BeginEpisode(e.task.instruction).ok());
    for (size_t t = 0; t < e.states.size(); ++t) {
      auto a = learner->Act(ObservationOf(e, t));
      auto b = loaded->Act(ObservationOf(e, t));
      ASSERT_TRUE(IsValidAction(a)) << "trained, step " << t;
      ASSERT_TRUE(IsValidAction(b)) << "loaded, step " << t;
      if (!Deterministic()) continue;
      for (size_t i = 0; i < 4; ++i) {
        EXPECT_NEAR((*a)[i], (*b)[i], 1e-6) << e.task.name << " step " << t << " component " << i;
      }
    }
  }
}

TEST_P(PolicyLearnerConformance, LoadOfMissingOrGarbagePathNamesIt) {
  auto learner = Make();
  ASSERT_TRUE(learner);
  const std::string missing = (scratch_ / "no-such-checkpoint").string();
  Status s = learner->Load(missing);
  EXPECT_FALSE(s.ok()) << "Load of a missing path succeeded";
  ExpectNotThrown(s, "Load(missing)");
  EXPECT_THAT(s.message(), HasSubstr(missing));

  const std::string garbage = (scratch_ / "garbage").string();
  std::ofstream(garbage) << "this is not a checkpoint \x01\x02\x03";
  Status g = learner->Load(garbage);
  EXPECT_FALSE(g.ok()) << "Load of a garbage file succeeded";
  ExpectNotThrown(g, "Load(garbage)");
  EXPECT_THAT(g.message(), HasSubstr(garbage));
  // a failed Load leaves nothing to act with
  ASSERT_TRUE(learner->BeginEpisode("reach the goal").ok());
  auto a = learner->Act(ObservationOf(episodes_.episodes()[0], 0));
  EXPECT_FALSE(a.ok()) << "Act after a failed Load returned an action";
}

INSTANTIATE_TEST_SUITE_P(Plugins, PolicyLearnerConformance, ::testing::ValuesIn(TargetsOfKind("policy_learner")),
                         TargetName());
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(PolicyLearnerConformance);

}  // namespace
}  // namespace demogen::testkit
