// The VideoGenerator conformance suite: what can be checked of any generator on a shipped
// scene with a real physics backend.
//
// The suite builds simulator-mujoco (found in the default plugin search directories:
// DEMOGEN_PLUGIN_PATH, then the install directory next to the running executable) with the
// reach scene of the shipped task suite, and asks for a one-step plan. A generator may hand
// back the sampled clip (at most request.max_frames frames) or every control step (at most
// one frame per control step the plan can take, plus the first), never more; each frame has
// the camera's size and is not empty, a pose video (if any) matches the video frame for
// frame, and a deterministic plugin returns identical output for the same request. A null
// simulator or an empty plan is a non-OK Status (a generator that needs no simulator may
// succeed without one), never a crash or an escaped exception.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>

#include <gmock/gmock.h>

#include "demogen/core/host.h"
#include "demogen/core/paths.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/core/tasks/task_suite.h"
#include "demogen/simulator.h"
#include "demogen/testkit/conformance.h"
#include "demogen/video_generator.h"

namespace demogen::testkit {
namespace {

using core::tasks::TaskSuite;
using ::testing::AnyOf;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr int kPlanSteps = 20;  // the one plan step's max_steps

// the MuJoCo backend the suite drives every generator with, found once per process
Expected<std::shared_ptr<Simulator>> MakeMujoco() {
  static core::PluginRegistry* registry = [] {
    auto* r = new core::PluginRegistry;
    r->SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({}));
    return r;
  }();
  auto info = registry->Find("simulator", "simulator-mujoco");
  if (!info.ok()) {
    return FailedPreconditionError(
        "the VideoGenerator suite needs the simulator-mujoco plugin to build its scene; install it next to "
        "demogen-plugin-check or point DEMOGEN_PLUGIN_PATH at its directory. " +
        info.status().message());
  }
  return core::CreatePlugin<Simulator>(*registry, **info, Config(),
                                       std::make_shared<core::PluginHost>("plugin.simulator-mujoco", "", ""));
}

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

// a status that came from the plugin, not from an exception the host caught
void ExpectNotThrown(const Status& s, const char* what) {
  if (s.ok()) return;
  EXPECT_THAT(s.message(), Not(AnyOf(HasSubstr(" threw an exception"), HasSubstr(" threw a non-standard exception"))))
      << what << " let an exception escape: " << s.ToString();
}

class VideoGeneratorConformance : public ::testing::TestWithParam<PluginTarget> {
 protected:
  void SetUp() override {
    auto sim = MakeMujoco();
    ASSERT_TRUE(sim.ok()) << sim.status().ToString();
    sim_ = *sim;
    auto task = Suite().Find("reach");
    ASSERT_TRUE(task.ok()) << task.status().ToString();
    request_.scene = (*task)->BuildScene();
    auto layout = (*task)->SampleLayout(3);
    ASSERT_TRUE(layout.ok()) << layout.status().ToString();
    request_.layout = *layout;
    Status built = sim_->Build(request_.scene);
    ASSERT_TRUE(built.ok()) << built.ToString();

    // one step: move toward the goal marker
    request_.prompt.instruction = (*task)->info.instruction;
    request_.prompt.text = (*task)->info.instruction;
    request_.plan.task = "reach";
    PlanStep step;
    step.primitive = "move";
    step.entity = "goal";
    step.offset = {0, 0, 0.02};
    step.max_steps = kPlanSteps;
    request_.plan.steps = {step};
    request_.seed = 11;
    request_.camera.width = 48;
    request_.camera.height = 32;
    request_.max_frames = 6;
    request_.frame_skip = 2;
    request_.simulator = sim_.get();
  }

  std::shared_ptr<VideoGenerator> Make() {
    auto made = Create<VideoGenerator>(GetParam());
    EXPECT_TRUE(made.ok()) << made.status().ToString();
    return made.ok() ? *made : nullptr;
  }
  bool Deterministic() const { return (GetParam().info->flags & DEMOGEN_PLUGIN_FLAG_DETERMINISTIC) != 0; }

  std::shared_ptr<Simulator> sim_;
  GenerateRequest request_;
};

TEST_P(VideoGeneratorConformance, FramesRespectTheRequest) {
  auto gen = Make();
  ASSERT_TRUE(gen);
  auto demo = gen->Generate(request_);
  ASSERT_TRUE(demo.ok()) << demo.status().ToString();
  const size_t most = std::max<size_t>(request_.max_frames, kPlanSteps + 1);
  ASSERT_GE(demo->video.frames.size(), 2u)
      << "contract (demogen/video_generator.h, Frames): a demo has at least 2 frames, one transition to label";
  ASSERT_TRUE(demo->video.camera.has_value())
      << "contract (demogen/video_generator.h, Frames): video.camera must be the camera the frames were made with "
         "(a labeler lifts pixels to 3-D with it)";
  EXPECT_EQ(demo->video.camera->width, request_.camera.width)
      << "contract (demogen/video_generator.h, Frames): video.camera is the request's camera";
  EXPECT_EQ(demo->video.camera->height, request_.camera.height)
      << "contract (demogen/video_generator.h, Frames): video.camera is the request's camera";
  EXPECT_LE(demo->video.frames.size(), most)
      << "more frames than the sampled clip (" << request_.max_frames << ") or one per control step ("
      << kPlanSteps + 1 << ")";
  EXPECT_GT(demo->video.fps, 0);
  for (size_t i = 0; i < demo->video.frames.size(); ++i) {
    const Image& f = demo->video.frames[i];
    ASSERT_EQ(f.width, request_.camera.width)
        << "contract (demogen/video_generator.h, Frames): frame " << i << " is not request.camera.width wide";
    ASSERT_EQ(f.height, request_.camera.height)
        << "contract (demogen/video_generator.h, Frames): frame " << i << " is not request.camera.height high";
    ASSERT_EQ(f.pixels.size(), static_cast<size_t>(f.width) * f.height * f.channels) << "frame " << i;
    ASSERT_TRUE(std::any_of(f.pixels.begin(), f.pixels.end(), [](uint8_t p) { return p != 0; }))
        << "frame " << i << " is all black";
  }
  if (!demo->pose_video.frames.empty()) {
    ASSERT_EQ(demo->pose_video.frames.size(), demo->video.frames.size()) << "one pose frame per video frame";
    for (const Image& f : demo->pose_video.frames) {
      ASSERT_EQ(f.width, request_.camera.width);
      ASSERT_EQ(f.height, request_.camera.height);
    }
  }
}

TEST_P(VideoGeneratorConformance, DeterministicPluginsRepeatThemselves) {
  if (!Deterministic()) GTEST_SKIP() << "the plugin does not declare DEMOGEN_PLUGIN_FLAG_DETERMINISTIC";
  auto gen = Make();
  ASSERT_TRUE(gen);
  auto a = gen->Generate(request_);
  auto b = gen->Generate(request_);
  ASSERT_TRUE(a.ok() && b.ok()) << a.status().ToString() << " / " << b.status().ToString();
  ASSERT_EQ(a->video.frames.size(), b->video.frames.size());
  for (size_t i = 0; i < a->video.frames.size(); ++i) {
    ASSERT_EQ(a->video.frames[i].pixels, b->video.frames[i].pixels)
        << "contract (demogen/video_generator.h, Determinism): the same request gave a different frame " << i;
  }
  ASSERT_EQ(a->pose_video.frames.size(), b->pose_video.frames.size());
  for (size_t i = 0; i < a->pose_video.frames.size(); ++i) {
    ASSERT_EQ(a->pose_video.frames[i].pixels, b->pose_video.frames[i].pixels) << "pose frame " << i << " differs";
  }
  EXPECT_EQ(a->metadata_json, b->metadata_json);
}

TEST_P(VideoGeneratorConformance, BadRequestsAreErrorsNotCrashes) {
  auto gen = Make();
  ASSERT_TRUE(gen);
  GenerateRequest empty = request_;
  empty.plan.steps.clear();
  auto r1 = gen->Generate(empty);
  EXPECT_FALSE(r1.ok()) << "an empty plan was accepted";
  ExpectNotThrown(r1.status(), "Generate(empty plan)");

  GenerateRequest no_sim = request_;
  no_sim.simulator = nullptr;
  auto r2 = gen->Generate(no_sim);
  ExpectNotThrown(r2.status(), "Generate(null simulator)");
  if (r2.ok()) {
    // a generator that needs no simulator must still respect the request
    EXPECT_FALSE(r2->video.frames.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Plugins, VideoGeneratorConformance, ::testing::ValuesIn(TargetsOfKind("video_generator")),
                         TargetName());
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(VideoGeneratorConformance);

}  // namespace
}  // namespace demogen::testkit
