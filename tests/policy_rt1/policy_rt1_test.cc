// policy-rt1 through the host: a square moves across the frame in one of four directions and
// the expert's action is that direction (mirrored under the second instruction), which no
// single frame shows. The policy learns it with a history of frames and fails without one;
// BeginEpisode clears the history; checkpoints round-trip and are refused with the path and
// both values when they do not fit; a missing image is named, frames of other sizes are
// resized; training needs no states, streams through a small cache, stops early on a stalled
// validation loss and when asked, and is deterministic given the seed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "demogen/config.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/learning.h"
#include "demogen/policy_learner.h"

namespace demogen {
namespace {

using ::testing::HasSubstr;

constexpr const char* kFollow = "follow the moving square";
constexpr const char* kMirror = "mirror the moving square";
constexpr int kSize = 32, kSquare = 6, kSpeed = 3, kLength = 6;

class QuietHost final : public HostContext {
 public:
  Logger& logger() override { return NullLogger(); }
  std::string run_dir() const override { return ""; }
  std::string cache_dir() const override { return "/tmp"; }
};

class NullMonitor final : public TrainingMonitor {
 public:
  void Report(int64_t, int64_t, const Metrics& metrics) override {
    for (const auto& [name, value] : metrics) {
      if (name == "loss") last_loss = value;
      if (name == "val_loss") ++validations;
    }
  }
  bool StopRequested() const override { return false; }
  double last_loss = -1;
  int validations = 0;
};

// records every report; asks to stop once StopRequested has been called `stop_after` times
class RecordingMonitor final : public TrainingMonitor {
 public:
  explicit RecordingMonitor(int64_t stop_after = -1) : stop_after_(stop_after) {}
  void Report(int64_t done, int64_t total, const Metrics& metrics) override {
    last_done = done;
    last_total = total;
    for (const auto& [name, value] : metrics) {
      if (name == "loss") losses.push_back(value);
      if (name == "val_loss") val_losses.push_back(value);
    }
  }
  bool StopRequested() const override { return stop_after_ >= 0 && ++calls_ > stop_after_; }
  int validations() const { return static_cast<int>(val_losses.size()); }
  int64_t last_done = -1, last_total = -1;
  std::vector<double> losses, val_losses;

 private:
  int64_t stop_after_;
  mutable int64_t calls_ = 0;
};

Image Frame(int x, int y) {
  Image im;
  im.width = im.height = kSize;
  im.pixels.assign(static_cast<size_t>(kSize * kSize * 3), 20);
  for (int r = y; r < y + kSquare; ++r) {
    for (int c = x; c < x + kSquare; ++c) {
      for (int k = 0; k < 3; ++k) im.pixels[static_cast<size_t>((r * kSize + c) * 3 + k)] = 230;
    }
  }
  return im;
}

// episodes of a square moving kSpeed pixels a step in one of four directions from a random
// start; action = (dx, dy, 0, +1) under kFollow, (-dx, -dy, 0, -1) under kMirror
EpisodeList MakeEpisodes(int episodes, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int dirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  EpisodeList list;
  for (int e = 0; e < episodes; ++e) {
    const int* d = dirs[rng() % 4];
    bool follow = rng() % 2 == 0;
    int travel = kSpeed * kLength, room = kSize - kSquare;
    auto start = [&](int dir) {
      int lo = dir < 0 ? travel : 0, hi = dir > 0 ? room - travel : room;
      return lo + static_cast<int>(rng() % static_cast<uint64_t>(hi - lo + 1));
    };
    int x = start(d[0]), y = start(d[1]);
    Episode ep;
    ep.task = {follow ? "follow" : "mirror", "synthetic", follow ? kFollow : kMirror};
    ep.seed = static_cast<uint64_t>(e);
    ep.provenance = "expert";
    for (int t = 0; t <= kLength; ++t) {
      ep.states.push_back(std::vector<double>(39, 0.0));
      ep.video.frames.push_back(Frame(x, y));
      if (t == kLength) break;
      double s = follow ? 1.0 : -1.0;
      ep.actions.push_back({s * d[0], s * d[1], 0.0, s});
      x += kSpeed * d[0];
      y += kSpeed * d[1];
    }
    ep.video.fps = 10;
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
const std::string kNet =
    "image_size = 32\ntokens_per_frame = 4\naction_bins = 3\nchannels = [8, 16]\nmodel_dim = 32\nheads = 2\nlayers = 1\n";

class PolicyRt1Test : public ::testing::Test {
 protected:
  void SetUp() override {
    registry_.SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({DEMOGEN_PLUGIN_DIR}));
    auto info = registry_.Find("policy_learner", "policy-rt1");
    ASSERT_TRUE(info.ok()) << info.status().ToString();
    info_ = *info;
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }

  Expected<std::shared_ptr<PolicyLearner>> TryMake(const std::string& toml) {
    auto config = Config::Parse(toml);
    if (!config.ok()) return config.status();
    return core::CreatePlugin<PolicyLearner>(registry_, *info_, *config, std::make_shared<QuietHost>());
  }
  std::shared_ptr<PolicyLearner> Make(const std::string& toml) {
    auto p = TryMake(toml);
    EXPECT_TRUE(p.ok()) << p.status().ToString();
    return p.ok() ? *p : nullptr;
  }
  std::shared_ptr<PolicyLearner> Trained(const std::string& toml, int episodes = 4) {
    auto policy = Make(toml);
    if (!policy) return nullptr;
    NullMonitor monitor;
    Status s = policy->Train(MakeEpisodes(episodes, 77), nullptr, monitor);
    EXPECT_TRUE(s.ok()) << s.ToString();
    return s.ok() ? policy : nullptr;
  }
  std::string TempDir() {
    if (dir_.empty()) {
      dir_ = (std::filesystem::temp_directory_path() / ("policy_rt1_test_" + std::to_string(::getpid()) + "_" +
                                                       ::testing::UnitTest::GetInstance()->current_test_info()->name()))
                 .string();
      std::filesystem::create_directories(dir_);
    }
    return dir_;
  }

  // fraction of held-out steps after the first (whose motion no policy can see) with every
  // action dimension right
  static double Accuracy(PolicyLearner& policy, const EpisodeList& test) {
    int right = 0, all = 0;
    for (const Episode& e : test.episodes()) {
      EXPECT_TRUE(policy.BeginEpisode(e.task.instruction).ok());
      for (size_t t = 0; t < e.actions.size(); ++t) {
        auto a = policy.Act(ObservationOf(e, t));
        EXPECT_TRUE(a.ok()) << a.status().ToString();
        if (!a.ok()) return 0;
        if (t == 0) continue;
        right += *a == e.actions[t];
        ++all;
      }
    }
    return static_cast<double>(right) / all;
  }

  core::PluginRegistry registry_;
  const core::PluginInfo* info_ = nullptr;
  std::string dir_;
};

TEST_F(PolicyRt1Test, LearnsMotionDirectionFromTheHistoryAndFailsWithoutIt) {
  // 320 episodes: with 160 the network overfits them and held-out accuracy varies with the
  // seed (0.75-0.97 for seeds 0-4); with 320 it is 0.91-0.99 for seeds 0-9 (0.99 for seed 0),
  // and 0-0.23 with a single frame
  EpisodeList demos = MakeEpisodes(320, 1);
  EpisodeList validation = MakeEpisodes(16, 2);
  EpisodeList test = MakeEpisodes(40, 3);
  const std::string training = "epochs = 30\nlearning_rate = 0.002\npatience = 0\nreport_every = 10\n";
  auto policy = Make(kNet + training + "history = 3\n");
  ASSERT_TRUE(policy);
  NullMonitor monitor;
  ASSERT_TRUE(policy->Train(demos, &validation, monitor).ok());
  EXPECT_EQ(monitor.validations, 30);
  double with_history = Accuracy(*policy, test);
  EXPECT_GT(with_history, 0.8) << "held-out steps with every action dimension in the expert's bin";

  // one frame shows where the square is, not where it goes: the same training gets few steps right
  auto single = Make(kNet + training + "history = 1\n");
  ASSERT_TRUE(single);
  NullMonitor single_monitor;
  ASSERT_TRUE(single->Train(demos, &validation, single_monitor).ok());
  double without = Accuracy(*single, test);
  EXPECT_LT(without, 0.4) << "a single frame should not tell the direction (with history: " << with_history << ")";
  std::printf("held-out accuracy: %.3f with a history of 3 frames, %.3f with 1\n", with_history, without);
}

TEST_F(PolicyRt1Test, BeginEpisodeClearsTheHistory) {
  auto policy = Trained(kNet + "history = 4\nepochs = 2\n");
  ASSERT_TRUE(policy);
  EpisodeList probe = MakeEpisodes(2, 9);
  auto run = [&](const Episode& e) {
    std::vector<Action> actions;
    EXPECT_TRUE(policy->BeginEpisode(e.task.instruction).ok());
    for (size_t t = 0; t < e.video.frames.size(); ++t) actions.push_back(*policy->Act(ObservationOf(e, t)));
    return actions;
  };
  auto b_alone = run(probe.episodes()[1]);
  run(probe.episodes()[0]);
  EXPECT_EQ(run(probe.episodes()[1]), b_alone) << "the second episode's actions depend on the first's frames";
}

TEST_F(PolicyRt1Test, SaveThenLoadGivesIdenticalActions) {
  auto policy = Trained(kNet + "history = 3\nepochs = 2\n");
  ASSERT_TRUE(policy);
  std::string path = TempDir() + "/ckpt";
  ASSERT_TRUE(policy->Save(path).ok());
  EXPECT_TRUE(std::filesystem::exists(path + "/policy-rt1.json"));
  // another seed and network shape in the config: the checkpoint's shape decides
  auto loaded = Make("image_size = 32\naction_bins = 3\nhistory = 3\nmodel_dim = 64\nseed = 4\n");
  ASSERT_TRUE(loaded);
  Status s = loaded->Load(path);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EpisodeList probe = MakeEpisodes(3, 10);
  for (const Episode& e : probe.episodes()) {
    ASSERT_TRUE(policy->BeginEpisode(e.task.instruction).ok());
    ASSERT_TRUE(loaded->BeginEpisode(e.task.instruction).ok());
    for (size_t t = 0; t < e.video.frames.size(); ++t) {
      auto a = policy->Act(ObservationOf(e, t));
      auto b = loaded->Act(ObservationOf(e, t));
      ASSERT_TRUE(a.ok() && b.ok());
      EXPECT_EQ(*a, *b);
    }
  }
}

TEST_F(PolicyRt1Test, LoadRefusesAnotherShapeNamingPathAndBothValues) {
  auto policy = Trained(kNet + "history = 3\nepochs = 1\n");
  ASSERT_TRUE(policy);
  std::string path = TempDir() + "/ckpt";
  ASSERT_TRUE(policy->Save(path).ok());
  struct Case {
    std::string config, found, wanted;
  };
  for (const Case& c : {Case{"image_size = 32\nhistory = 3\naction_bins = 256\n", "action_bins = 3", "action_bins = 256"},
                        Case{"image_size = 32\nhistory = 6\naction_bins = 3\n", "history = 3", "history = 6"},
                        Case{"image_size = 64\nhistory = 3\naction_bins = 3\n", "image_size = 32", "image_size = 64"}}) {
    auto other = Make(c.config);
    ASSERT_TRUE(other);
    Status s = other->Load(path);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << c.config;
    EXPECT_THAT(s.message(), HasSubstr(path));
    EXPECT_THAT(s.message(), HasSubstr(c.found));
    EXPECT_THAT(s.message(), HasSubstr(c.wanted));
    ASSERT_TRUE(other->BeginEpisode(kFollow).ok());
    EXPECT_EQ(other->Act(ObservationOf(MakeEpisodes(1, 5).episodes()[0], 0)).status().code(), StatusCode::kFailedPrecondition);
  }

  // another architecture (policy-bc's header in a policy-rt1 file), garbage, garbage weights
  std::string dir = TempDir();
  std::filesystem::create_directories(dir + "/other");
  std::ofstream(dir + "/other/policy-rt1.json") << R"({"architecture": "policy-bc/state-mlp", "version": 1})";
  Status s = policy->Load(dir + "/other");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(dir + "/other"));
  EXPECT_THAT(s.message(), HasSubstr("policy-bc/state-mlp"));
  std::ofstream(dir + "/garbage") << "not a checkpoint";
  s = policy->Load(dir + "/garbage");
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr(dir + "/garbage"));
  std::ofstream(path + "/weights.pt", std::ios::trunc) << "garbage weights";
  s = Make(kNet + "history = 3\n")->Load(path);
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr(path + "/weights.pt"));
}

TEST_F(PolicyRt1Test, MissingOrBadImagesAreRefusedNamingTheCamera) {
  auto policy = Trained(kNet + "history = 2\nepochs = 1\ncamera = \"wrist\"\n");
  ASSERT_TRUE(policy);
  ASSERT_TRUE(policy->BeginEpisode(kFollow).ok());
  Episode e = MakeEpisodes(1, 6).episodes()[0];
  auto a = policy->Act(ObservationOf(e, 0));  // its frame is under "agentview"
  EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(a.status().message(), HasSubstr("'wrist'"));
  EXPECT_THAT(a.status().message(), HasSubstr("agentview"));
  Observation o;
  o.images.emplace("wrist", e.video.frames[0]);
  EXPECT_TRUE(policy->Act(o).ok());
  o.images["wrist"].channels = 4;  // 4 channels in a buffer of 3
  EXPECT_EQ(policy->Act(o).status().code(), StatusCode::kInvalidArgument);
  // frames of other sizes are resized, grey ones replicated to RGB
  Image large = Frame(10, 10);
  large.width = large.height = 16;
  large.pixels.resize(16 * 16 * 3);
  o.images["wrist"] = large;
  EXPECT_TRUE(policy->Act(o).ok()) << "a 16x16 frame is resized to 32x32";
  Image grey;
  grey.width = grey.height = 40;
  grey.channels = 1;
  grey.pixels.assign(40 * 40, 30);
  o.images["wrist"] = grey;
  EXPECT_TRUE(policy->Act(o).ok()) << "a grey frame is replicated to RGB";

  // training data without video
  std::vector<Episode> episodes = MakeEpisodes(2, 7).episodes();
  episodes[1].video = Video{};
  NullMonitor monitor;
  Status s = policy->Train(EpisodeList(episodes), nullptr, monitor);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("episode 1"));
  EXPECT_THAT(s.message(), HasSubstr("no video"));
}

TEST_F(PolicyRt1Test, RefusesFewerThanTwoBins) {
  for (const char* bins : {"action_bins = 0\n", "action_bins = 1\n"}) {
    auto p = TryMake(bins);
    EXPECT_FALSE(p.ok());
    EXPECT_THAT(p.status().message(), HasSubstr("action_bins"));
    EXPECT_THAT(p.status().message(), HasSubstr("discrete"));
  }
}

TEST_F(PolicyRt1Test, StreamsChunksWhenFramesExceedTheCache) {
  // 1 MiB holds 341 frames of 32x32: 200 episodes of 6 windows stream in 4 chunks per epoch
  auto policy = Make(kNet + "history = 2\nepochs = 1\ncache_mib = 1\n");
  ASSERT_TRUE(policy);
  NullMonitor monitor;
  ASSERT_TRUE(policy->Train(MakeEpisodes(200, 8), nullptr, monitor).ok());
  EXPECT_GT(monitor.last_loss, 0);
}

TEST_F(PolicyRt1Test, TrainsAndActsWithoutStates) {
  // a dataset labelled without states reaches learners with none; the policy reads only frames
  std::vector<Episode> episodes = MakeEpisodes(4, 17).episodes();
  for (Episode& e : episodes) e.states.clear();
  auto policy = Make(kNet + "history = 2\nepochs = 1\n");
  ASSERT_TRUE(policy);
  NullMonitor monitor;
  Status s = policy->Train(EpisodeList(episodes), nullptr, monitor);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_TRUE(policy->BeginEpisode(kMirror).ok());
  Observation o;
  o.images.emplace("agentview", episodes[0].video.frames[0]);
  EXPECT_TRUE(policy->Act(o).ok());
}

TEST_F(PolicyRt1Test, ValidationKeepsTheBestWeightsAndStopsEarly) {
  auto policy = Make(kNet + "history = 2\nepochs = 500\npatience = 2\nlearning_rate = 0.01\n");
  ASSERT_TRUE(policy);
  EpisodeList validation = MakeEpisodes(4, 16);
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(MakeEpisodes(6, 11), &validation, monitor).ok());
  ASSERT_GT(monitor.validations(), 2);
  EXPECT_LT(monitor.last_done, monitor.last_total) << "patience 2 should end 500 epochs early on 6 episodes";
  // the checkpoint holds the best epoch's weights: its header says the lowest validation loss
  std::string path = TempDir() + "/ckpt";
  ASSERT_TRUE(policy->Save(path).ok());
  std::ifstream in(path + "/policy-rt1.json");
  auto header = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  ASSERT_FALSE(header.is_discarded());
  EXPECT_DOUBLE_EQ(header.value("best_val_loss", -1.0), *std::min_element(monitor.val_losses.begin(), monitor.val_losses.end()));
  EXPECT_LT(header.value("best_val_loss", -1.0), monitor.val_losses.back()) << "the last epochs did not improve";
}

TEST_F(PolicyRt1Test, StopRequestedEndsTrainingWithinAStep) {
  auto policy = Make(kNet + "history = 2\nepochs = 1000\nbatch_size = 4\nreport_every = 1\n");
  ASSERT_TRUE(policy);
  RecordingMonitor monitor(/*stop_after=*/7);
  ASSERT_TRUE(policy->Train(MakeEpisodes(4, 12), nullptr, monitor).ok());
  EXPECT_EQ(monitor.last_done, 7);
  EXPECT_EQ(monitor.last_total, 6000);
  ASSERT_TRUE(policy->BeginEpisode(kFollow).ok());
  EXPECT_TRUE(policy->Act(ObservationOf(MakeEpisodes(1, 13).episodes()[0], 0)).ok()) << "the state so far is kept";
}

// two trainings with the same seed in one process give the same losses and actions, another
// seed other losses (initialisation does not draw from torch's process-wide generator, which
// libtorch seeds from the system's entropy in every process)
TEST_F(PolicyRt1Test, DeterministicGivenSeed) {
  EpisodeList demos = MakeEpisodes(8, 14);
  EpisodeList probe = MakeEpisodes(4, 15);
  auto train = [&](int seed, std::vector<double>* losses) {
    auto policy = Make(kNet + "history = 3\nepochs = 2\nbatch_size = 8\nreport_every = 1\nseed = " + std::to_string(seed) + "\n");
    RecordingMonitor monitor;
    EXPECT_TRUE(policy->Train(demos, nullptr, monitor).ok());
    *losses = monitor.losses;
    std::vector<Action> actions;
    for (const Episode& e : probe.episodes()) {
      EXPECT_TRUE(policy->BeginEpisode(e.task.instruction).ok());
      for (size_t t = 0; t < e.actions.size(); ++t) actions.push_back(*policy->Act(ObservationOf(e, t)));
    }
    return actions;
  };
  std::vector<double> first, again, other;
  auto actions = train(3, &first);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(train(3, &again), actions);
  EXPECT_EQ(again, first) << "the same seed gave other losses";
  train(4, &other);
  EXPECT_NE(other, first) << "another seed gave the same losses";
}

}  // namespace
}  // namespace demogen
