// The DynamicsLabeler conformance suite: what can be checked of any labeler on two tiny
// synthetic episodes with video (learning_data.h: 128x128 frames, 39-D states, 4-D actions).
//
// A labeler is created and destroyed; Train returns a Status, never an escaped exception,
// and stops promptly when the monitor asks (OK, at most one more report, within 10 s); Label
// of an empty video, and of a video whose frames differ in size, is InvalidArgument. For a
// learned labeler (not DEMOGEN_PLUGIN_FLAG_ORACLE): Label before Train or Load is an error;
// after Train it gives one state per frame and one finite 4-D action per transition; Save then
// Load into a new instance labels alike (within 1e-6 when deterministic); Load of a missing
// path or a garbage file is an error naming the path. An oracle reads recorded actions from
// the generator's metadata, which the suite cannot forge for every oracle, so the learned
// checks are skipped for it. The test config (--config) should make training short.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <unistd.h>

#include <gmock/gmock.h>

#include "demogen/dynamics_labeler.h"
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

::testing::AssertionResult IsValidLabels(const Expected<Labels>& labels, size_t frames) {
  if (!labels.ok()) return ::testing::AssertionFailure() << labels.status().ToString();
  if (labels->states.size() != frames) {
    return ::testing::AssertionFailure() << labels->states.size() << " states for " << frames << " frames";
  }
  if (labels->actions.size() != frames - 1) {
    return ::testing::AssertionFailure() << labels->actions.size() << " actions for " << frames - 1 << " transitions";
  }
  for (size_t t = 0; t < labels->actions.size(); ++t) {
    const Action& a = labels->actions[t];
    if (a.size() != 4) return ::testing::AssertionFailure() << "action " << t << " is " << a.size() << "-D, not 4-D";
    for (double v : a) {
      if (!std::isfinite(v)) return ::testing::AssertionFailure() << "action " << t << " is not finite";
    }
  }
  return ::testing::AssertionSuccess();
}

class DynamicsLabelerConformance : public ::testing::TestWithParam<PluginTarget> {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    scratch_ = fs::temp_directory_path() /
               ("demogen-labeler-suite-" + GetParam().TestName() + "-" + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(scratch_);
    fs::create_directories(scratch_);
    episodes_ = internal::SyntheticEpisodes();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch_, ec);
  }
  std::shared_ptr<DynamicsLabeler> Make() {
    auto made = Create<DynamicsLabeler>(GetParam());
    EXPECT_TRUE(made.ok()) << made.status().ToString();
    return made.ok() ? *made : nullptr;
  }
  std::shared_ptr<DynamicsLabeler> Trained() {
    auto labeler = Make();
    if (!labeler) return nullptr;
    CountingMonitor monitor;
    EpisodeList validation({episodes_.episodes()[1]});
    Status s = labeler->Train(episodes_, &validation, monitor);
    EXPECT_TRUE(s.ok()) << "Train: " << s.ToString();
    return s.ok() ? labeler : nullptr;
  }
  bool Deterministic() const { return (GetParam().info->flags & DEMOGEN_PLUGIN_FLAG_DETERMINISTIC) != 0; }
  bool Oracle() const { return (GetParam().info->flags & DEMOGEN_PLUGIN_FLAG_ORACLE) != 0; }
  const Video& video() const { return episodes_.episodes()[0].video; }

  fs::path scratch_;
  EpisodeList episodes_;
};

TEST_P(DynamicsLabelerConformance, CreatesAndDestroys) {
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(Make()) << "create #" << i;
}

TEST_P(DynamicsLabelerConformance, TrainsOnTinyEpisodes) {
  auto labeler = Make();
  ASSERT_TRUE(labeler);
  CountingMonitor monitor;
  Status s = labeler->Train(episodes_, nullptr, monitor);
  ExpectNotThrown(s, "Train");
  EXPECT_TRUE(s.ok())
      << "contract (demogen/dynamics_labeler.h, Train): Train on episodes with what the kind needs succeeds; got "
      << s.ToString();
}

TEST_P(DynamicsLabelerConformance, StopsPromptlyWhenAsked) {
  auto labeler = Make();
  ASSERT_TRUE(labeler);
  CountingMonitor monitor(/*stop_after=*/1);
  Status s = labeler->Train(episodes_, nullptr, monitor);
  ExpectNotThrown(s, "Train");
  ASSERT_TRUE(s.ok()) << "Train must return OK when the monitor asks to stop: " << s.ToString();
  if (monitor.reports() > 0) {
    EXPECT_TRUE(monitor.stopped()) << "Train reported but never asked StopRequested() afterwards";
    EXPECT_LE(monitor.reports_after_stop(), 1) << "Train went on reporting after StopRequested() said true";
    EXPECT_LT(monitor.seconds_since_stop(), 10.0) << "Train took more than 10 s to return after the stop";
  }
}

TEST_P(DynamicsLabelerConformance, EmptyOrMixedSizeVideoIsInvalidArgument) {
  auto labeler = Oracle() ? Make() : Trained();
  ASSERT_TRUE(labeler);
  auto empty = labeler->Label(Video{}, "");
  ExpectNotThrown(empty.status(), "Label(empty)");
  ASSERT_FALSE(empty.ok()) << "Label of an empty video succeeded";
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidArgument) << empty.status().ToString();

  Video mixed = video();
  Image& small = mixed.frames[1];
  small.width = small.height = internal::kFrameSize / 2;
  small.pixels.resize(static_cast<size_t>(small.width) * small.height * small.channels);
  auto labels = labeler->Label(mixed, "");
  ExpectNotThrown(labels.status(), "Label(mixed sizes)");
  ASSERT_FALSE(labels.ok()) << "Label of a video with frames of two sizes succeeded";
  EXPECT_EQ(labels.status().code(), StatusCode::kInvalidArgument) << labels.status().ToString();
}

TEST_P(DynamicsLabelerConformance, LabelBeforeTrainOrLoadIsAnError) {
  if (Oracle()) GTEST_SKIP() << "an oracle needs no training";
  auto labeler = Make();
  ASSERT_TRUE(labeler);
  auto labels = labeler->Label(video(), "");
  EXPECT_FALSE(labels.ok())
      << "contract (demogen/dynamics_labeler.h, Lifetime): Label before Train or Load is an error; it succeeded";
  ExpectNotThrown(labels.status(), "Label");
}

TEST_P(DynamicsLabelerConformance, LabelsEveryFrameAfterTraining) {
  if (Oracle()) GTEST_SKIP() << "an oracle labels from the generator's metadata";
  auto labeler = Trained();
  ASSERT_TRUE(labeler);
  EXPECT_TRUE(IsValidLabels(labeler->Label(video(), ""), video().frames.size()));
}

TEST_P(DynamicsLabelerConformance, SaveThenLoadLabelsAlike) {
  if (Oracle()) GTEST_SKIP() << "an oracle labels from the generator's metadata";
  auto labeler = Trained();
  ASSERT_TRUE(labeler);
  const std::string path = (scratch_ / "checkpoint").string();
  Status saved = labeler->Save(path);
  ASSERT_TRUE(saved.ok())
      << "contract (demogen/dynamics_labeler.h, Save): Save after Train creates the checkpoint path; got "
      << saved.ToString();
  ASSERT_TRUE(fs::exists(path)) << "Save wrote nothing at " << path;
  auto loaded = Make();
  ASSERT_TRUE(loaded);
  Status s = loaded->Load(path);
  ASSERT_TRUE(s.ok())
      << "contract (demogen/dynamics_labeler.h, Load): Load reads what Save wrote; got " << s.ToString();
  auto a = labeler->Label(video(), "");
  auto b = loaded->Label(video(), "");
  ASSERT_TRUE(IsValidLabels(a, video().frames.size()));
  ASSERT_TRUE(IsValidLabels(b, video().frames.size()));
  if (!Deterministic()) return;
  for (size_t t = 0; t < a->actions.size(); ++t) {
    for (size_t i = 0; i < 4; ++i) EXPECT_NEAR(a->actions[t][i], b->actions[t][i], 1e-6) << "action " << t;
  }
}

TEST_P(DynamicsLabelerConformance, LoadOfMissingOrGarbagePathNamesIt) {
  if (Oracle()) GTEST_SKIP() << "an oracle has no learned state to load";
  auto labeler = Make();
  ASSERT_TRUE(labeler);
  const std::string missing = (scratch_ / "no-such-checkpoint").string();
  Status s = labeler->Load(missing);
  EXPECT_FALSE(s.ok()) << "Load of a missing path succeeded";
  ExpectNotThrown(s, "Load(missing)");
  EXPECT_THAT(s.message(), HasSubstr(missing));
  const std::string garbage = (scratch_ / "garbage").string();
  std::ofstream(garbage) << "this is not a checkpoint \x01\x02\x03";
  Status g = labeler->Load(garbage);
  EXPECT_FALSE(g.ok()) << "Load of a garbage file succeeded";
  ExpectNotThrown(g, "Load(garbage)");
  EXPECT_THAT(g.message(), HasSubstr(garbage));
}

INSTANTIATE_TEST_SUITE_P(Plugins, DynamicsLabelerConformance, ::testing::ValuesIn(TargetsOfKind("dynamics_labeler")),
                         TargetName());
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(DynamicsLabelerConformance);

}  // namespace
}  // namespace demogen::testkit
