// policy-lcbc through the host: it learns a visual task whose action only the frame and the
// instruction tell (a bright square on one side; "toward" and "away" instructions with
// opposite actions; the state is constant), continuous and binned (the latter through a frame
// cache too small for the data, so training streams); checkpoints round-trip and are refused
// with the path and both values when they do not fit; it stops when asked and early on a
// stalled validation loss; a missing image is refused naming the camera, an image of another
// size is resized; training is deterministic given the seed; keypoint tokens learn the task and
// round-trip; with pause_steps the frames of a
// wait the hand leaves later are trained toward the motion that ends it (and the pause rule on
// its own).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "demogen/config.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/learning.h"
#include "demogen/policy_learner.h"
#include "pauses.h"

namespace demogen {
namespace {

using ::testing::HasSubstr;

constexpr const char* kToward = "move toward the bright square";
constexpr const char* kAway = "move away from the bright square";
constexpr int kSide = 48;    // of the synthetic frames; the test configs' networks read 32x32
constexpr int kSquare = 10;  // side of the bright square

class QuietHost final : public HostContext {
 public:
  Logger& logger() override { return NullLogger(); }
  std::string run_dir() const override { return ""; }
  std::string cache_dir() const override { return "/tmp"; }
};

// records reports; asks to stop once StopRequested has been called `stop_after` times
class RecordingMonitor final : public TrainingMonitor {
 public:
  explicit RecordingMonitor(int64_t stop_after = -1) : stop_after_(stop_after) {}
  void Report(int64_t done, int64_t total, const Metrics& metrics) override {
    last_done = done;
    last_total = total;
    for (const auto& [name, value] : metrics) {
      names.push_back(name);
      if (name == "loss") last_loss = value;
    }
  }
  bool StopRequested() const override { return stop_after_ >= 0 && ++calls_ > stop_after_; }
  int64_t last_done = -1, last_total = -1;
  double last_loss = -1;
  std::vector<std::string> names;

 private:
  int64_t stop_after_;
  mutable int64_t calls_ = 0;
};

// a dark noisy frame of side `side` with a bright square whose top-left corner is at (x, y) in
// 48-pixel units (scaled with the frame)
Image Frame(double x, double y, int side, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> noise(10, 70);
  Image im;
  im.width = im.height = side;
  im.channels = 3;
  im.pixels.resize(static_cast<size_t>(side) * side * 3);
  for (auto& p : im.pixels) p = static_cast<uint8_t>(noise(rng));
  const double scale = static_cast<double>(side) / kSide;
  const int x0 = static_cast<int>(x * scale), y0 = static_cast<int>(y * scale), s = static_cast<int>(kSquare * scale);
  for (int yy = y0; yy < std::min(side, y0 + s); ++yy) {
    for (int xx = x0; xx < std::min(side, x0 + s); ++xx) {
      for (int c = 0; c < 3; ++c) im.pixels[(static_cast<size_t>(yy) * side + xx) * 3 + c] = c == 2 ? 120 : 240;
    }
  }
  return im;
}

// the expert: along x toward the square's side (or away), along y toward the square's height
// (or away), gripper closed toward / open away
Action Expert(double x, double y, bool toward) {
  const double side = x + kSquare / 2.0 > kSide / 2.0 ? 1.0 : -1.0;
  const double height = (y + kSquare / 2.0) / kSide * 2.0 - 1.0;  // -1 top .. +1 bottom
  return toward ? Action{side, height, 0.0, 1.0} : Action{-side, -height, 0.0, -1.0};
}

// episodes of a square drifting a little each step, the state constant (only the frame and
// the instruction tell the action); even episodes "toward", odd "away"
EpisodeList MakeEpisodes(int episodes, int length, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> left(1, 13), right(25, 37), height(1, 37), drift(-1, 1);
  EpisodeList list;
  for (int e = 0; e < episodes; ++e) {
    bool toward = e % 2 == 0;
    Episode ep;
    ep.task = {toward ? "toward" : "away", "synthetic", toward ? kToward : kAway};
    ep.seed = static_cast<uint64_t>(e);
    ep.provenance = "expert";
    double x = (rng() % 2) ? right(rng) : left(rng), y = height(rng);
    for (int t = 0; t <= length; ++t) {
      ep.states.push_back(std::vector<double>(39, 0.25));
      ep.video.frames.push_back(Frame(x, y, kSide, rng));
      if (t < length) ep.actions.push_back(Expert(x, y, toward));
      x = std::clamp(x + drift(rng), 0.0, 38.0);
      if (std::abs(x + kSquare / 2.0 - kSide / 2.0) < 3) x = x < 19 ? 13 : 25;  // stay clear of the middle
      y = std::clamp(y + drift(rng), 0.0, 38.0);
    }
    ep.video.fps = 80;
    list.push_back(std::move(ep));
  }
  return list;
}

Observation ObservationOf(const Episode& e, size_t t) {
  Observation o;
  o.state = e.states[t];
  o.images.emplace("agentview", e.video.frames[t]);
  return o;
}

// a small network reading 32x32
constexpr const char* kSmall =
    "image_size = 32\nconv_channels = [8, 16]\nmodel_dim = 32\nlayers = 1\nheads = 2\nfeedforward_dim = 64\n"
    "";

class PolicyLcbcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    registry_.SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({DEMOGEN_PLUGIN_DIR}));
    auto info = registry_.Find("policy_learner", "policy-lcbc");
    ASSERT_TRUE(info.ok()) << info.status().ToString();
    info_ = *info;
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }

  std::shared_ptr<PolicyLearner> Make(const std::string& toml) {
    auto config = Config::Parse(toml);
    EXPECT_TRUE(config.ok()) << config.status().ToString();
    auto p = core::CreatePlugin<PolicyLearner>(registry_, *info_, *config, std::make_shared<QuietHost>());
    EXPECT_TRUE(p.ok()) << p.status().ToString();
    return p.ok() ? *p : nullptr;
  }

  std::string TempDir() {
    if (dir_.empty()) {
      dir_ = (std::filesystem::temp_directory_path() / ("policy_lcbc_test_" + std::to_string(::getpid()) + "_" +
                                                       ::testing::UnitTest::GetInstance()->current_test_info()->name()))
                 .string();
      std::filesystem::create_directories(dir_);
    }
    return dir_;
  }

  // a trained policy saved at TempDir()/name
  std::string SavedCheckpoint(const std::string& toml, const std::string& name) {
    auto policy = Make(toml);
    RecordingMonitor monitor;
    EXPECT_TRUE(policy->Train(MakeEpisodes(4, 4, 8), nullptr, monitor).ok());
    std::string path = TempDir() + "/" + name;
    EXPECT_TRUE(policy->Save(path).ok());
    return path;
  }

  // fractions of held-out steps the policy gets right: {the x direction and the gripper by
  // sign, the y action within `tolerance` (binned: in the expert's bin)}
  std::pair<double, double> Accuracy(PolicyLearner& policy, int bins, double tolerance) {
    EpisodeList test = MakeEpisodes(40, 5, 999);
    int sides = 0, heights = 0, all = 0;
    for (const Episode& e : test.episodes()) {
      EXPECT_TRUE(policy.BeginEpisode(e.task.instruction).ok());
      for (size_t t = 0; t < e.actions.size(); ++t) {
        auto a = policy.Act(ObservationOf(e, t));
        EXPECT_TRUE(a.ok()) << a.status().ToString();
        if (!a.ok()) return {0, 0};
        const Action& want = e.actions[t];
        sides += (*a)[0] * want[0] > 0 && (*a)[3] * want[3] > 0;
        if (bins > 0) {
          double centre = std::round((want[1] + 1) * 0.5 * (bins - 1)) * 2.0 / (bins - 1) - 1;
          heights += std::abs((*a)[1] - centre) < 1e-6;
        } else {
          heights += std::abs((*a)[1] - want[1]) < tolerance;
        }
        ++all;
      }
    }
    return {static_cast<double>(sides) / all, static_cast<double>(heights) / all};
  }

  // a policy trained with `extra` config on `demos` of the synthetic task (25 epochs), checked
  // to have learned it
  std::shared_ptr<PolicyLearner> LearnedTheTask(const std::string& extra, const EpisodeList& demos) {
    auto policy = Make(std::string(kSmall) + "epochs = 25\nbatch_size = 32\nlearning_rate = 0.002\n" + extra);
    if (!policy) return nullptr;
    RecordingMonitor monitor;
    Status s = policy->Train(demos, nullptr, monitor);
    EXPECT_TRUE(s.ok()) << s.ToString();
    auto [sides, heights] = Accuracy(*policy, 0, 0.3);
    EXPECT_GT(sides, 0.95) << "fraction of held-out steps with the x direction and the gripper right";
    EXPECT_GT(heights, 0.7) << "fraction of held-out steps with the y action within 0.3";
    return policy;
  }

  // the action "toward" at `e`'s first frame of a policy trained for 2 epochs with `extra` config
  Action BrieflyTrainedAction(const std::string& extra, const Episode& e) {
    auto policy = Make(std::string(kSmall) + "epochs = 2\nbatch_size = 8\n" + extra);
    RecordingMonitor monitor;
    EXPECT_TRUE(policy->Train(MakeEpisodes(6, 5, 12), nullptr, monitor).ok());
    EXPECT_TRUE(policy->BeginEpisode(kToward).ok());
    return *policy->Act(ObservationOf(e, 0));
  }

  core::PluginRegistry registry_;
  const core::PluginInfo* info_ = nullptr;
  std::string dir_;
};

TEST_F(PolicyLcbcTest, LearnsTheVisualTaskFromFramesAndInstructions) {
  auto policy = Make(std::string(kSmall) + "epochs = 25\nbatch_size = 32\nlearning_rate = 0.002\n");
  ASSERT_TRUE(policy);
  EpisodeList demos = MakeEpisodes(200, 4, 1);
  RecordingMonitor monitor;
  Status s = policy->Train(demos, nullptr, monitor);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_THAT(monitor.names, ::testing::Contains("loss"));
  EXPECT_THAT(monitor.names, ::testing::Contains("samples_per_s"));
  EXPECT_EQ(monitor.last_done, monitor.last_total);
  auto [sides, heights] = Accuracy(*policy, 0, 0.3);
  EXPECT_GT(sides, 0.95) << "fraction of held-out steps with the x direction and the gripper right";
  EXPECT_GT(heights, 0.7) << "fraction of held-out steps with the y action within 0.3";

  // the same frame under the two instructions: opposite motion and gripper
  const Episode& e = demos.episodes()[0];
  ASSERT_TRUE(policy->BeginEpisode(kToward).ok());
  auto toward = policy->Act(ObservationOf(e, 0));
  ASSERT_TRUE(policy->BeginEpisode(kAway).ok());
  auto away = policy->Act(ObservationOf(e, 0));
  ASSERT_TRUE(toward.ok() && away.ok());
  EXPECT_LT((*toward)[0] * (*away)[0], 0.0) << "opposite x directions";
  EXPECT_GT((*toward)[3], 0.5);
  EXPECT_LT((*away)[3], -0.5);
}

TEST_F(PolicyLcbcTest, LearnsBinnedActionsStreamingThroughASmallCache) {
  // 800 pairs of 3 KiB frames do not fit 1 MiB: training reads them in shuffled chunks every epoch
  auto policy = Make(std::string(kSmall) + "epochs = 25\nbatch_size = 32\nlearning_rate = 0.002\naction_bins = 3\ncache_mib = 1\n");
  ASSERT_TRUE(policy);
  EpisodeList demos = MakeEpisodes(200, 4, 2);
  RecordingMonitor monitor;
  Status s = policy->Train(demos, nullptr, monitor);
  ASSERT_TRUE(s.ok()) << s.ToString();
  auto [sides, heights] = Accuracy(*policy, 3, 0);
  EXPECT_GT(sides, 0.95) << "fraction of held-out steps with the x direction and the gripper right";
  EXPECT_GT(heights, 0.7) << "fraction of held-out steps with the y action in the expert's bin";
  ASSERT_TRUE(policy->BeginEpisode(kToward).ok());
  auto a = policy->Act(ObservationOf(demos.episodes()[0], 2));
  ASSERT_TRUE(a.ok());
  for (double x : *a) EXPECT_TRUE(x == -1.0 || x == 0.0 || x == 1.0) << x;
}

TEST_F(PolicyLcbcTest, ValidationKeepsTheBestWeightsAndStopsEarly) {
  auto policy = Make(std::string(kSmall) + "epochs = 500\npatience = 2\nlearning_rate = 0.01\n");
  ASSERT_TRUE(policy);
  EpisodeList demos = MakeEpisodes(6, 6, 3);
  EpisodeList validation = MakeEpisodes(4, 6, 4);
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(demos, &validation, monitor).ok());
  EXPECT_THAT(monitor.names, ::testing::Contains("val_loss"));
  EXPECT_LT(monitor.last_done, monitor.last_total) << "patience 2 should end 500 epochs early on 6 episodes";
}

TEST_F(PolicyLcbcTest, StopRequestedEndsTrainingWithinAStep) {
  auto policy = Make(std::string(kSmall) + "epochs = 1000\nbatch_size = 4\nreport_every = 1\n");
  ASSERT_TRUE(policy);
  EpisodeList demos = MakeEpisodes(4, 4, 5);
  RecordingMonitor monitor(/*stop_after=*/7);
  ASSERT_TRUE(policy->Train(demos, nullptr, monitor).ok());
  EXPECT_EQ(monitor.last_done, 7);
  EXPECT_EQ(monitor.last_total, 4000);
  ASSERT_TRUE(policy->BeginEpisode(kToward).ok());
  EXPECT_TRUE(policy->Act(ObservationOf(demos.episodes()[0], 0)).ok()) << "the state so far is kept";
}

TEST_F(PolicyLcbcTest, SaveThenLoadGivesIdenticalActions) {
  auto policy = Make(std::string(kSmall) + "epochs = 2\n");
  ASSERT_TRUE(policy);
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(MakeEpisodes(6, 5, 6), nullptr, monitor).ok());
  std::string path = TempDir() + "/ckpt";
  ASSERT_TRUE(policy->Save(path).ok());
  EXPECT_TRUE(std::filesystem::exists(path + "/policy-lcbc.json"));
  EXPECT_TRUE(std::filesystem::exists(path + "/weights.pt"));

  // a fresh instance with another seed and network shape in its config: the checkpoint decides
  auto loaded = Make("image_size = 32\nmodel_dim = 16\nlayers = 3\nseed = 5\n");
  ASSERT_TRUE(loaded);
  Status s = loaded->Load(path);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EpisodeList probe = MakeEpisodes(1, 6, 7);
  for (const std::string instruction : {kToward, kAway, "an instruction of unseen words"}) {
    ASSERT_TRUE(policy->BeginEpisode(instruction).ok());
    ASSERT_TRUE(loaded->BeginEpisode(instruction).ok());
    for (size_t t = 0; t < probe.episodes()[0].states.size(); ++t) {
      auto a = policy->Act(ObservationOf(probe.episodes()[0], t));
      auto b = loaded->Act(ObservationOf(probe.episodes()[0], t));
      ASSERT_TRUE(a.ok() && b.ok());
      EXPECT_EQ(*a, *b);
    }
  }
}

TEST_F(PolicyLcbcTest, LoadRefusesAnotherBinCountOrImageSizeNamingPathAndBoth) {
  std::string path = SavedCheckpoint(std::string(kSmall) + "epochs = 1\n", "continuous-32");

  auto binned = Make("image_size = 32\naction_bins = 256\n");
  ASSERT_TRUE(binned);
  Status s = binned->Load(path);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(path));
  EXPECT_THAT(s.message(), HasSubstr("action_bins = 0"));
  EXPECT_THAT(s.message(), HasSubstr("action_bins = 256"));

  auto bigger = Make("image_size = 64\n");
  ASSERT_TRUE(bigger);
  s = bigger->Load(path);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(path));
  EXPECT_THAT(s.message(), HasSubstr("image_size = 32"));
  EXPECT_THAT(s.message(), HasSubstr("image_size = 64"));

  auto with_state = Make("image_size = 32\nuse_state = true\n");
  s = with_state->Load(path);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("use_state = false"));
  ASSERT_TRUE(bigger->BeginEpisode(kToward).ok());
  EXPECT_EQ(bigger->Act(ObservationOf(MakeEpisodes(1, 1, 1).episodes()[0], 0)).status().code(), StatusCode::kFailedPrecondition);
}

TEST_F(PolicyLcbcTest, LoadRefusesGarbageAndOtherArchitecturesNamingThePath) {
  auto policy = Make("");
  ASSERT_TRUE(policy);
  std::string dir = TempDir();

  std::string file = dir + "/garbage.pt";
  std::ofstream(file) << "not a checkpoint";
  Status s = policy->Load(file);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr(file));

  std::filesystem::create_directories(dir + "/bad-header");
  std::ofstream(dir + "/bad-header/policy-lcbc.json") << "{ garbage";
  s = policy->Load(dir + "/bad-header");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(dir + "/bad-header/policy-lcbc.json"));

  // another architecture: policy-bc's state MLP
  std::filesystem::create_directories(dir + "/other");
  std::ofstream(dir + "/other/policy-lcbc.json") << R"({"architecture": "policy-bc/state-mlp", "version": 1})";
  s = policy->Load(dir + "/other");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(dir + "/other"));
  EXPECT_THAT(s.message(), HasSubstr("policy-bc/state-mlp"));
  EXPECT_THAT(s.message(), HasSubstr("policy-lcbc/cnn-transformer"));

  // a good header over garbage weights
  std::string path = SavedCheckpoint(std::string(kSmall) + "epochs = 1\n", "ckpt");
  std::ofstream(path + "/weights.pt", std::ios::trunc) << "garbage weights";
  auto fresh = Make(kSmall);
  s = fresh->Load(path);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr(path + "/weights.pt"));
}

TEST_F(PolicyLcbcTest, MissingImagesAreRefusedAndOtherSizesResized) {
  auto policy = Make(std::string(kSmall) + "epochs = 15\nbatch_size = 32\nlearning_rate = 0.002\n");
  ASSERT_TRUE(policy);
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(MakeEpisodes(80, 6, 9), nullptr, monitor).ok());
  ASSERT_TRUE(policy->BeginEpisode(kToward).ok());

  // no image, or only another camera's
  Observation none{std::vector<double>(39, 0.25), {}};
  auto s = policy->Act(none).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("'agentview'"));
  EXPECT_THAT(s.message(), HasSubstr("eval.images = true"));
  std::mt19937_64 rng(3);
  Observation other = none;
  other.images.emplace("wrist", Frame(30, 20, kSide, rng));
  s = policy->Act(other).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("wrist"));

  // the same scenes at 96x96 and 20x30 (resized to 32x32) and in grey: the side is still read
  int right = 0;
  for (int i = 0; i < 20; ++i) {
    const double x = i % 2 ? 30 : 3, y = 2 + i;
    for (Image frame : {Frame(x, y, 96, rng), Frame(x, y, kSide, rng)}) {
      Observation o = none;
      o.images.emplace("agentview", frame);
      auto a = policy->Act(o);
      ASSERT_TRUE(a.ok()) << a.status().ToString();
      right += (*a)[0] * Expert(x, y, true)[0] > 0;
    }
  }
  EXPECT_GE(right, 36) << "of 40 frames at 96x96 and 48x48";
  Image odd = Frame(30, 10, kSide, rng);
  odd.width = 20;
  odd.height = 30;
  odd.pixels.resize(20 * 30 * 3);
  Observation o = none;
  o.images.emplace("agentview", odd);
  EXPECT_TRUE(policy->Act(o).ok()) << "a non-square frame is resized";
  Image grey;
  grey.width = grey.height = 40;
  grey.channels = 1;
  grey.pixels.assign(40 * 40, 30);
  o.images["agentview"] = grey;
  EXPECT_TRUE(policy->Act(o).ok()) << "a grey frame is replicated to RGB";

  // broken frames
  Image broken = Frame(3, 3, kSide, rng);
  broken.pixels.resize(100);
  o.images["agentview"] = broken;
  s = policy->Act(o).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("agentview"));
  broken = Frame(3, 3, kSide, rng);
  broken.channels = 2;
  o.images["agentview"] = broken;
  EXPECT_EQ(policy->Act(o).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(PolicyLcbcTest, ReadsTheConfiguredCameraAndOptionallyTheState) {
  auto policy = Make(std::string(kSmall) + "epochs = 1\ncamera = \"front\"\nuse_state = true\n");
  ASSERT_TRUE(policy);
  RecordingMonitor monitor;
  EpisodeList demos = MakeEpisodes(4, 4, 10);
  ASSERT_TRUE(policy->Train(demos, nullptr, monitor).ok());
  ASSERT_TRUE(policy->BeginEpisode(kAway).ok());
  Observation o{demos.episodes()[0].states[0], {}};
  o.images.emplace("front", demos.episodes()[0].video.frames[0]);
  EXPECT_TRUE(policy->Act(o).ok());
  EXPECT_EQ(policy->Act(ObservationOf(demos.episodes()[0], 0)).status().code(), StatusCode::kInvalidArgument)
      << "only 'agentview' given";
  o.state.resize(38);
  auto s = policy->Act(o).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("38"));
  EXPECT_THAT(s.message(), HasSubstr("39"));

  // a checkpoint with the state token round-trips
  std::string path = TempDir() + "/with-state";
  ASSERT_TRUE(policy->Save(path).ok());
  auto loaded = Make(std::string(kSmall) + "camera = \"front\"\nuse_state = true\n");
  ASSERT_TRUE(loaded->Load(path).ok());
  ASSERT_TRUE(loaded->BeginEpisode(kAway).ok());
  o.state = demos.episodes()[0].states[0];
  ASSERT_TRUE(policy->BeginEpisode(kAway).ok());
  EXPECT_EQ(*policy->Act(o), *loaded->Act(o));
}

// Episodes whose action only the state's first dimension tells (the frames show the square at
// one place): with state_dims = 4 the token reads the leading four values of 39-D states
// (experts) and 4-D ones (labelled demos) alike; without it the mixed sizes are refused.
TEST_F(PolicyLcbcTest, StateDimsReadsTheLeadingDimensionsOfLongerAndShorterStates) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> lead(-1, 1), rest(-5, 5);
  auto episodes = [&](int n, size_t dims_of_odd) {
    std::vector<Episode> list;
    for (int e = 0; e < n; ++e) {
      Episode ep;
      ep.task = {"toward", "synthetic", kToward};
      ep.seed = static_cast<uint64_t>(e);
      ep.provenance = e % 2 ? "generated+labeler-pose" : "expert";
      const size_t dims = e % 2 ? dims_of_odd : 39;
      for (int t = 0; t <= 4; ++t) {
        std::vector<double> state(dims);
        for (size_t k = 0; k < dims; ++k) state[k] = k == 0 ? lead(rng) : rest(rng);
        if (t < 4) ep.actions.push_back(Action{state[0] > 0 ? 1.0 : -1.0, 0.0, 0.0, 0.0});
        ep.states.push_back(std::move(state));
        ep.video.frames.push_back(Frame(5, 5, kSide, rng));
      }
      ep.video.fps = 80;
      list.push_back(std::move(ep));
    }
    return EpisodeList(std::move(list));
  };
  const std::string config = std::string(kSmall) + "use_state = true\nstate_dims = 4\n";
  auto policy = Make(config + "epochs = 30\nbatch_size = 32\nlearning_rate = 0.003\n");
  ASSERT_TRUE(policy);
  RecordingMonitor monitor;
  Status trained = policy->Train(episodes(120, 4), nullptr, monitor);
  ASSERT_TRUE(trained.ok()) << trained.ToString();

  // acting on 39-D states it has never seen, and on 4-D ones
  ASSERT_TRUE(policy->BeginEpisode(kToward).ok());
  int right = 0, all = 0;
  for (size_t dims : {size_t{39}, size_t{4}}) {
    for (int i = 0; i < 40; ++i) {
      Observation o;
      o.state.resize(dims);
      for (size_t k = 0; k < dims; ++k) o.state[k] = k == 0 ? (i % 2 ? 0.6 : -0.6) : rest(rng);
      o.images.emplace("agentview", Frame(5, 5, kSide, rng));
      auto a = policy->Act(o);
      ASSERT_TRUE(a.ok()) << a.status().ToString();
      right += ((*a)[0] > 0) == (o.state[0] > 0);
      ++all;
    }
  }
  EXPECT_GT(static_cast<double>(right) / all, 0.9) << "the x direction follows the state's first dimension";

  // a state shorter than the token reads is refused, saying what it needs
  Observation shorter{{0.5, 0.0, 0.0}, {}};
  shorter.images.emplace("agentview", Frame(5, 5, kSide, rng));
  Status s = policy->Act(shorter).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("at least 4"));

  // the checkpoint records it: loading under another state_dims is refused naming both
  std::string path = TempDir() + "/leading";
  ASSERT_TRUE(policy->Save(path).ok());
  auto all_dims = Make(std::string(kSmall) + "use_state = true\n");
  s = all_dims->Load(path);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("state_dims = 4"));
  EXPECT_THAT(s.message(), HasSubstr("state_dims = 0"));
  auto same = Make(config);
  ASSERT_TRUE(same->Load(path).ok());
  ASSERT_TRUE(same->BeginEpisode(kToward).ok());
  EXPECT_EQ(same->Act(shorter).status().code(), StatusCode::kInvalidArgument);

  // without state_dims every state must have the first one's size; a demo with fewer
  // dimensions than state_dims is refused
  s = Make(std::string(kSmall) + "use_state = true\nepochs = 1\n")->Train(episodes(4, 4), nullptr, monitor);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("4-D state"));
  s = Make(config + "epochs = 1\n")->Train(episodes(4, 3), nullptr, monitor);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("3-D state"));
}

TEST_F(PolicyLcbcTest, BadCallsAndTrainingData) {
  auto policy = Make(std::string(kSmall) + "epochs = 1\n");
  ASSERT_TRUE(policy);
  EpisodeList demos = MakeEpisodes(2, 4, 11);
  EXPECT_EQ(policy->Act(ObservationOf(demos.episodes()[0], 0)).status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(policy->Save(TempDir() + "/x").code(), StatusCode::kFailedPrecondition);
  RecordingMonitor monitor;
  EXPECT_EQ(policy->Train(EpisodeList{}, nullptr, monitor).code(), StatusCode::kInvalidArgument);

  // episodes without video
  std::vector<Episode> episodes = demos.episodes();
  episodes[1].video = Video{};
  Status s = policy->Train(EpisodeList(episodes), nullptr, monitor);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("episode 1"));
  EXPECT_THAT(s.message(), HasSubstr("video"));

  // a NaN action
  episodes = demos.episodes();
  episodes[1].actions[2][0] = std::nan("");
  s = policy->Train(EpisodeList(episodes), nullptr, monitor);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("episode 1"));
  EXPECT_THAT(s.message(), HasSubstr("step 2"));

  // an episode begun before training acts once trained
  ASSERT_TRUE(policy->BeginEpisode(kAway).ok());
  ASSERT_TRUE(policy->Train(demos, nullptr, monitor).ok());
  EXPECT_TRUE(policy->Act(ObservationOf(demos.episodes()[0], 0)).ok());
}

TEST_F(PolicyLcbcTest, RefusesBadShapes) {
  for (const char* toml : {"action_bins = 1\n", "model_dim = 30\nheads = 4\n", "conv_channels = []\n",
                           "image_size = 16\naugment_shift = 8\n"}) {
    auto config = Config::Parse(toml);
    ASSERT_TRUE(config.ok());
    auto p = core::CreatePlugin<PolicyLearner>(registry_, *info_, *config, std::make_shared<QuietHost>());
    EXPECT_FALSE(p.ok()) << toml;
  }
}

TEST_F(PolicyLcbcTest, ShiftAugmentationStillLearnsTheTaskAndChangesTraining) {
  // frames moved by up to 2 of 32 pixels each time a batch reads them: the square's side of the
  // frame (and the instruction) still decide the action
  EpisodeList demos = MakeEpisodes(200, 4, 1);
  ASSERT_TRUE(LearnedTheTask("augment_shift = 2\n", demos));

  // the shift is drawn per batch from the seed: the same seed trains the same weights, and
  // the shifted frames train other weights than the unmoved ones
  const Episode& e = demos.episodes()[0];
  const Action a = BrieflyTrainedAction("augment_shift = 3\n", e);
  EXPECT_EQ(a, BrieflyTrainedAction("augment_shift = 3\n", e));
  EXPECT_NE(a, BrieflyTrainedAction("", e));
}

TEST_F(PolicyLcbcTest, ChunkedActionsLearnTheTaskAndActAveragesTheChunksCoveringAStep) {
  // each frame predicts its action and the next three (chunk_size 4); Act averages the
  // predictions made for the current step by this and the three previous frames
  EpisodeList demos = MakeEpisodes(200, 4, 1);
  auto chunked = LearnedTheTask("chunk_size = 4\n", demos);
  ASSERT_TRUE(chunked);

  // the second step of an episode averages two predictions: it differs from the same frame's
  // own prediction, which is what a new episode's first step gives again
  const Episode& e = demos.episodes()[0];
  auto step = [&](size_t t) { return *chunked->Act(ObservationOf(e, t)); };
  ASSERT_TRUE(chunked->BeginEpisode(kToward).ok());
  step(0);
  const Action second = step(1);
  ASSERT_TRUE(chunked->BeginEpisode(kToward).ok());
  const Action alone = step(1);
  EXPECT_NE(second, alone);
  ASSERT_TRUE(chunked->BeginEpisode(kToward).ok());
  EXPECT_EQ(step(1), alone) << "BeginEpisode forgets the previous episode's chunks";

  // the checkpoint keeps the chunk: a loaded copy acts the same, another chunk_size is refused
  std::string path = TempDir() + "/chunked";
  ASSERT_TRUE(chunked->Save(path).ok());
  auto loaded = Make("image_size = 32\nchunk_size = 4\n");
  ASSERT_TRUE(loaded);
  Status s = loaded->Load(path);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_TRUE(chunked->BeginEpisode(kAway).ok());
  ASSERT_TRUE(loaded->BeginEpisode(kAway).ok());
  for (size_t t = 0; t < e.actions.size(); ++t) EXPECT_EQ(*chunked->Act(ObservationOf(e, t)), *loaded->Act(ObservationOf(e, t)));
  auto single = Make("image_size = 32\n");
  s = single->Load(path);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(path));
  EXPECT_THAT(s.message(), HasSubstr("chunk_size = 4"));
  EXPECT_THAT(s.message(), HasSubstr("chunk_size = 1"));
}

TEST_F(PolicyLcbcTest, FilmConditionedConvolutionsLearnTheTaskAndRoundTrip) {
  // the instruction scales and shifts the convolutions' channels: the task, whose action the
  // instruction flips, is still learned, training differs from the unconditioned network, and
  // a checkpoint brings the FiLM layers back (the checkpoint's shape decides, as for the others)
  EpisodeList demos = MakeEpisodes(200, 4, 1);
  auto film = LearnedTheTask("film = true\n", demos);
  ASSERT_TRUE(film);

  std::string path = TempDir() + "/film";
  ASSERT_TRUE(film->Save(path).ok());
  auto loaded = Make("image_size = 32\n");
  ASSERT_TRUE(loaded);
  Status s = loaded->Load(path);
  ASSERT_TRUE(s.ok()) << s.ToString();
  const Episode& e = demos.episodes()[1];
  for (const char* instruction : {kToward, kAway}) {
    ASSERT_TRUE(film->BeginEpisode(instruction).ok());
    ASSERT_TRUE(loaded->BeginEpisode(instruction).ok());
    for (size_t t = 0; t < e.actions.size(); ++t) EXPECT_EQ(*film->Act(ObservationOf(e, t)), *loaded->Act(ObservationOf(e, t)));
  }

  EXPECT_NE(BrieflyTrainedAction("film = true\n", demos.episodes()[0]), BrieflyTrainedAction("", demos.episodes()[0]));
}

TEST_F(PolicyLcbcTest, KeypointTokensLearnTheTaskAndRoundTrip) {
  // spatial-softmax keypoints of the last feature map join the tokens: the task, whose action
  // depends on where the square is, is learned; training differs from the network without
  // them; a checkpoint brings them back whatever the loading config says
  EpisodeList demos = MakeEpisodes(200, 4, 1);
  auto keypoints = LearnedTheTask("keypoints = 8\n", demos);
  ASSERT_TRUE(keypoints);

  std::string path = TempDir() + "/keypoints";
  ASSERT_TRUE(keypoints->Save(path).ok());
  auto loaded = Make("image_size = 32\n");
  ASSERT_TRUE(loaded);
  Status s = loaded->Load(path);
  ASSERT_TRUE(s.ok()) << s.ToString();
  const Episode& e = demos.episodes()[1];
  ASSERT_TRUE(keypoints->BeginEpisode(kAway).ok());
  ASSERT_TRUE(loaded->BeginEpisode(kAway).ok());
  for (size_t t = 0; t < e.actions.size(); ++t) EXPECT_EQ(*keypoints->Act(ObservationOf(e, t)), *loaded->Act(ObservationOf(e, t)));

  EXPECT_NE(BrieflyTrainedAction("keypoints = 4\n", demos.episodes()[0]), BrieflyTrainedAction("", demos.episodes()[0]));
}

// the state of a hand at `hand` (metres) with the gripper reading `openness`, 39 values
std::vector<double> HandState(double x, double y, double z, double openness) {
  std::vector<double> s(39, 0.25);
  s[0] = x, s[1] = y, s[2] = z, s[3] = openness;
  return s;
}

TEST(PausesTest, APauseTheHandLeavesIsCutFromTheTargetsAndOneToTheEndIsKept) {
  // the hand moves 2 cm a step for steps 0-9 (its state at 10 is where the pause is), stays for
  // the states 10-40, moves again from the action at 40 to 49, and stays from state 50 on
  std::vector<std::vector<double>> states;
  double y = 0.4;
  for (int t = 0; t <= 80; ++t) {
    states.push_back(HandState(0.0, y, 0.2, 1.0));
    if (t < 10 || (t >= 40 && t < 50)) y += 0.02;
  }
  policy_lcbc::PauseRule rule;
  rule.steps = 20;
  // the actions 10-39 kept the hand where it was; from 50 on the hand stays to the end
  std::vector<int64_t> kept = policy_lcbc::KeptSteps(states, 80, rule);
  std::vector<int64_t> want;
  for (int64_t t = 0; t < 80; ++t) {
    if (t < 10 || t >= 40) want.push_back(t);
  }
  EXPECT_EQ(kept, want);

  // a pair in the pause is given the actions that end it; one before it reads past it; one in
  // the final hold, its own action, the last repeated
  EXPECT_EQ(policy_lcbc::TargetSteps(kept, 15, 3), (std::vector<int64_t>{40, 41, 42}));
  EXPECT_EQ(policy_lcbc::TargetSteps(kept, 8, 4), (std::vector<int64_t>{8, 9, 40, 41}));
  EXPECT_EQ(policy_lcbc::TargetSteps(kept, 79, 2), (std::vector<int64_t>{79, 79}));

  // without pauses every step is kept and the targets are t, t + 1, ... as before the option
  std::vector<int64_t> all(80);
  for (int64_t t = 0; t < 80; ++t) all[static_cast<size_t>(t)] = t;
  EXPECT_EQ(policy_lcbc::TargetSteps(all, 78, 3), (std::vector<int64_t>{78, 79, 79}));
  rule.steps = 0;
  EXPECT_EQ(policy_lcbc::KeptSteps(states, 80, rule), all) << "pause_steps = 0 is off";
  rule.steps = 20;
  EXPECT_EQ(policy_lcbc::KeptSteps(std::vector<std::vector<double>>(80, {0.0, 0.4, 0.2}), 80, rule), all)
      << "states without the gripper reading: read as they are";
  EXPECT_EQ(policy_lcbc::KeptSteps({}, 80, rule), all) << "no states: read as they are";

  // the fingers closing while the hand stays is no pause, and nor is a hand that creeps on
  // farther than the radius over the window
  for (int t = 12; t <= 30; ++t) states[static_cast<size_t>(t)][3] = 1.0 - 0.05 * (t - 11);
  kept = policy_lcbc::KeptSteps(states, 80, rule);
  EXPECT_TRUE(std::find(kept.begin(), kept.end(), 11) != kept.end());
  EXPECT_TRUE(std::find(kept.begin(), kept.end(), 25) != kept.end());
  // a hold the hand is jolted out of for three steps and comes back to is kept whole
  std::vector<std::vector<double>> jolted;
  for (int t = 0; t <= 80; ++t) jolted.push_back(HandState(0.0, t >= 30 && t < 33 ? 0.42 : 0.4, 0.2, 1.0));
  EXPECT_EQ(policy_lcbc::KeptSteps(jolted, 80, rule), all);
  std::vector<std::vector<double>> creep;
  for (int t = 0; t <= 60; ++t) creep.push_back(HandState(0.0, 0.4 + 0.0006 * t, 0.2, 1.0));  // 1.2 cm per 20 steps
  EXPECT_EQ(policy_lcbc::KeptSteps(creep, 60, rule).size(), 60u);
}

TEST_F(PolicyLcbcTest, PauseStepsTrainsTheFramesOfAPauseTowardTheMotionThatEndsIt) {
  // the synthetic task's episodes, each first waiting 4 steps (the hand stays, the action is
  // zero) and then moving with the expert's action: the frames alone do not tell a waiting
  // step from a moving one, so a policy trained on the actions as they are gives the waiting
  // frames the mean of zero and the expert's action; with pause_steps it gives them the action
  // that ends the wait, the expert's
  EpisodeList demos = MakeEpisodes(200, 8, 1);
  EpisodeList test = MakeEpisodes(40, 8, 999);
  for (EpisodeList* list : {&demos, &test}) {
    EpisodeList paused;
    for (Episode e : list->episodes()) {
      for (size_t t = 0; t < e.states.size(); ++t) {
        e.states[t] = HandState(0.0, 0.4 + 0.02 * static_cast<double>(std::max<size_t>(t, 4) - 4), 0.2, 1.0);
      }
      for (size_t t = 0; t < 4; ++t) e.actions[t] = {0.0, 0.0, 0.0, 0.0};
      paused.push_back(std::move(e));
    }
    *list = std::move(paused);
  }
  auto waiting_x = [&](const std::string& extra) {
    auto policy = Make(std::string(kSmall) + "epochs = 25\nbatch_size = 32\nlearning_rate = 0.002\n" + extra);
    RecordingMonitor monitor;
    Status s = policy->Train(demos, nullptr, monitor);
    EXPECT_TRUE(s.ok()) << s.ToString();
    double sum = 0;
    int n = 0;
    for (const Episode& e : test.episodes()) {
      EXPECT_TRUE(policy->BeginEpisode(e.task.instruction).ok());
      for (size_t t = 0; t < 4; ++t, ++n) sum += std::abs((*policy->Act(ObservationOf(e, t)))[0]);
    }
    return sum / n;  // the expert's x action is +-1
  };
  EXPECT_GT(waiting_x("pause_steps = 2\n"), 0.8);
  EXPECT_LT(waiting_x(""), 0.7);
}

TEST_F(PolicyLcbcTest, DeterministicGivenSeed) {
  EpisodeList demos = MakeEpisodes(6, 5, 12);
  auto train = [&](int seed) {
    auto policy = Make(std::string(kSmall) + "epochs = 3\nbatch_size = 8\nseed = " + std::to_string(seed) + "\n");
    RecordingMonitor monitor;
    EXPECT_TRUE(policy->Train(demos, nullptr, monitor).ok());
    EXPECT_TRUE(policy->BeginEpisode(kAway).ok());
    std::vector<Action> actions;
    for (size_t t = 0; t < demos.episodes()[1].states.size(); ++t) actions.push_back(*policy->Act(ObservationOf(demos.episodes()[1], t)));
    return actions;
  };
  auto a = train(3);
  EXPECT_EQ(a, train(3));
  EXPECT_NE(a, train(4));
}

}  // namespace
}  // namespace demogen
