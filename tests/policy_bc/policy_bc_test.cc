// policy-bc through the host: it learns an expert whose action is a known function of state
// and instruction (two instructions with opposite actions), continuous and binned; checkpoints
// round-trip and are refused with the path when they do not fit; it stops when asked; bad
// observations get InvalidArgument; training is deterministic given the seed.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <unistd.h>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "demogen/config.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/learning.h"
#include "demogen/policy_learner.h"

namespace demogen {
namespace {

using ::testing::HasSubstr;

constexpr const char* kTowards = "move the hand to the goal";
constexpr const char* kAway = "move the hand away from the goal";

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

// the expert: towards the goal (hand = state[0:3], goal = state[36:39]) with the gripper
// closed, or away from it with the gripper open
Action Expert(const std::vector<double>& s, bool towards) {
  Action a(4);
  for (int k = 0; k < 3; ++k) {
    double d = std::tanh(3.0 * (s[36 + k] - s[k]));
    a[k] = towards ? d : -d;
  }
  a[3] = towards ? 1.0 : -1.0;
  return a;
}

// expert-like episodes: the hand follows the expert from a random start to a random goal; four
// other state dimensions are fresh noise every step (so a state does not tell its episode, and
// with it the instruction), the rest constant as MetaWorld's padding is
EpisodeList MakeEpisodes(int episodes, int length, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  EpisodeList list;
  for (int e = 0; e < episodes; ++e) {
    bool towards = e % 2 == 0;
    Episode ep;
    ep.task = {towards ? "reach" : "retreat", "synthetic", towards ? kTowards : kAway};
    ep.seed = static_cast<uint64_t>(e);
    ep.provenance = "expert";
    std::vector<double> s(39, 0.0);
    for (int k : {0, 1, 2, 36, 37, 38}) s[k] = u(rng);
    s[10] = 0.5;
    for (int t = 0; t < length; ++t) {
      Action a = Expert(s, towards);
      ep.states.push_back(s);
      ep.actions.push_back(a);
      for (int k = 0; k < 3; ++k) s[k] = std::clamp(s[k] + 0.05 * a[k], -1.5, 1.5);
      for (int k = 3; k < 7; ++k) s[k] = u(rng);
    }
    ep.states.push_back(s);
    list.push_back(std::move(ep));
  }
  return list;
}

class PolicyBcTest : public ::testing::Test {
 protected:
  void SetUp() override {
    registry_.SetSearchDirs(core::PluginRegistry::DefaultSearchDirs({DEMOGEN_PLUGIN_DIR}));
    auto info = registry_.Find("policy_learner", "policy-bc");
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
      dir_ = (std::filesystem::temp_directory_path() / ("policy_bc_test_" + std::to_string(::getpid()) + "_" +
                                                       ::testing::UnitTest::GetInstance()->current_test_info()->name()))
                 .string();
      std::filesystem::create_directories(dir_);
    }
    return dir_;
  }

  // fraction of held-out steps whose action the policy gets right: continuous within
  // `tolerance` on every dimension, binned in the expert's bin on every dimension
  double Accuracy(PolicyLearner& policy, int bins, double tolerance) {
    EpisodeList test = MakeEpisodes(40, 15, 999);
    int right = 0, all = 0;
    for (const Episode& e : test.episodes()) {
      EXPECT_TRUE(policy.BeginEpisode(e.task.instruction).ok());
      for (size_t t = 0; t < e.actions.size(); ++t) {
        auto a = policy.Act(Observation{e.states[t], {}});
        EXPECT_TRUE(a.ok()) << a.status().ToString();
        if (!a.ok()) return 0;
        bool ok = true;
        for (int k = 0; k < 4; ++k) {
          double want = e.actions[t][k];
          if (bins > 0) {
            double centre = std::round((want + 1) * 0.5 * (bins - 1)) * 2.0 / (bins - 1) - 1;
            ok = ok && std::abs((*a)[k] - centre) < 1e-6;
          } else {
            ok = ok && std::abs((*a)[k] - want) < tolerance;
          }
        }
        right += ok;
        ++all;
      }
    }
    return static_cast<double>(right) / all;
  }

  core::PluginRegistry registry_;
  const core::PluginInfo* info_ = nullptr;
  std::string dir_;
};

constexpr const char* kSmall = "hidden_sizes = [128, 128]\nepochs = 60\nbatch_size = 128\nlearning_rate = 0.002\n";

TEST_F(PolicyBcTest, LearnsTheInstructionConditionedExpertContinuous) {
  auto policy = Make(kSmall);
  ASSERT_TRUE(policy);
  EpisodeList demos = MakeEpisodes(200, 15, 1);
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(demos, nullptr, monitor).ok());
  EXPECT_THAT(monitor.names, ::testing::Contains("loss"));
  EXPECT_THAT(monitor.names, ::testing::Contains("samples_per_s"));
  EXPECT_EQ(monitor.last_done, monitor.last_total);
  EXPECT_LT(monitor.last_loss, 0.01);
  double accuracy = Accuracy(*policy, 0, 0.15);
  EXPECT_GT(accuracy, 0.9) << "fraction of held-out steps with every action dimension within 0.15";

  // the same state under the two instructions: opposite motion and gripper
  const Episode& e = demos.episodes()[0];
  ASSERT_TRUE(policy->BeginEpisode(kTowards).ok());
  auto towards = policy->Act(Observation{e.states[0], {}});
  ASSERT_TRUE(policy->BeginEpisode(kAway).ok());
  auto away = policy->Act(Observation{e.states[0], {}});
  ASSERT_TRUE(towards.ok() && away.ok());
  EXPECT_GT((*towards)[3], 0.5);
  EXPECT_LT((*away)[3], -0.5);
  for (double x : *towards) EXPECT_LE(std::abs(x), 1.0);
}

TEST_F(PolicyBcTest, LearnsTheExpertWithBinnedActions) {
  auto policy = Make(std::string(kSmall) + "action_bins = 3\n");
  ASSERT_TRUE(policy);
  EpisodeList demos = MakeEpisodes(200, 15, 2);
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(demos, nullptr, monitor).ok());
  EXPECT_GT(Accuracy(*policy, 3, 0), 0.85) << "fraction of held-out steps with every dimension in the expert's bin";
  // actions are bin centres
  ASSERT_TRUE(policy->BeginEpisode(kTowards).ok());
  auto a = policy->Act(Observation{demos.episodes()[0].states[5], {}});
  ASSERT_TRUE(a.ok());
  for (double x : *a) EXPECT_TRUE(x == -1.0 || x == 0.0 || x == 1.0) << x;
}

TEST_F(PolicyBcTest, ValidationKeepsTheBestWeightsAndStopsEarly) {
  auto policy = Make("hidden_sizes = [32]\nepochs = 500\nbatch_size = 64\npatience = 2\nlearning_rate = 0.05\n");
  ASSERT_TRUE(policy);
  EpisodeList demos = MakeEpisodes(6, 30, 3);
  EpisodeList validation = MakeEpisodes(4, 30, 4);
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(demos, &validation, monitor).ok());
  EXPECT_THAT(monitor.names, ::testing::Contains("val_loss"));
  EXPECT_LT(monitor.last_done, monitor.last_total) << "patience 2 should end 500 epochs early on 180 pairs";
}

TEST_F(PolicyBcTest, StopRequestedEndsTrainingWithinAStep) {
  auto policy = Make("hidden_sizes = [32]\nepochs = 1000\nbatch_size = 16\nreport_every = 1\n");
  ASSERT_TRUE(policy);
  EpisodeList demos = MakeEpisodes(4, 40, 5);
  RecordingMonitor monitor(/*stop_after=*/7);
  ASSERT_TRUE(policy->Train(demos, nullptr, monitor).ok());
  EXPECT_EQ(monitor.last_done, 7);
  EXPECT_EQ(monitor.last_total, 10000);
  ASSERT_TRUE(policy->BeginEpisode(kTowards).ok());
  EXPECT_TRUE(policy->Act(Observation{demos.episodes()[0].states[0], {}}).ok()) << "the state so far is kept";
}

TEST_F(PolicyBcTest, SaveThenLoadGivesIdenticalActions) {
  const std::string config = "hidden_sizes = [64, 32]\nepochs = 3\n";
  auto policy = Make(config);
  ASSERT_TRUE(policy);
  EpisodeList demos = MakeEpisodes(6, 30, 6);
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(demos, nullptr, monitor).ok());
  std::string path = TempDir() + "/ckpt";
  ASSERT_TRUE(policy->Save(path).ok());
  EXPECT_TRUE(std::filesystem::exists(path + "/policy-bc.json"));

  // a fresh instance with another seed and shape in its config: the checkpoint decides
  auto loaded = Make("hidden_sizes = [8]\nseed = 5\n");
  ASSERT_TRUE(loaded);
  Status s = loaded->Load(path);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EpisodeList probe = MakeEpisodes(1, 10, 7);
  for (const std::string instruction : {kTowards, kAway, "an instruction of unseen words"}) {
    ASSERT_TRUE(policy->BeginEpisode(instruction).ok());
    ASSERT_TRUE(loaded->BeginEpisode(instruction).ok());
    for (const auto& state : probe.episodes()[0].states) {
      auto a = policy->Act(Observation{state, {}});
      auto b = loaded->Act(Observation{state, {}});
      ASSERT_TRUE(a.ok() && b.ok());
      EXPECT_EQ(*a, *b);
    }
  }
}

TEST_F(PolicyBcTest, LoadRefusesAnotherBinCountNamingPathAndBoth) {
  auto policy = Make("hidden_sizes = [16]\nepochs = 1\n");
  ASSERT_TRUE(policy);
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(MakeEpisodes(2, 10, 8), nullptr, monitor).ok());
  std::string path = TempDir() + "/continuous";
  ASSERT_TRUE(policy->Save(path).ok());
  auto binned = Make("action_bins = 256\n");
  ASSERT_TRUE(binned);
  Status s = binned->Load(path);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(path));
  EXPECT_THAT(s.message(), HasSubstr("action_bins = 0"));
  EXPECT_THAT(s.message(), HasSubstr("action_bins = 256"));
  EXPECT_THAT(binned->Act(Observation{std::vector<double>(39, 0.0), {}}).status().code(), StatusCode::kFailedPrecondition);
}

TEST_F(PolicyBcTest, LoadRefusesGarbageAndOtherArchitecturesNamingThePath) {
  auto policy = Make("");
  ASSERT_TRUE(policy);
  std::string dir = TempDir();

  // a plain file that is not a checkpoint directory
  std::string file = dir + "/garbage.pt";
  std::ofstream(file) << "not a checkpoint";
  Status s = policy->Load(file);
  EXPECT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr(file));

  // a directory with an unreadable header
  std::filesystem::create_directories(dir + "/bad-header");
  std::ofstream(dir + "/bad-header/policy-bc.json") << "{ garbage";
  s = policy->Load(dir + "/bad-header");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(dir + "/bad-header/policy-bc.json"));

  // another architecture
  std::filesystem::create_directories(dir + "/other");
  std::ofstream(dir + "/other/policy-bc.json") << R"({"architecture": "policy-rt1/transformer", "version": 1})";
  s = policy->Load(dir + "/other");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(dir + "/other"));
  EXPECT_THAT(s.message(), HasSubstr("policy-rt1/transformer"));

  // a good header over garbage weights
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(MakeEpisodes(2, 10, 9), nullptr, monitor).ok());
  ASSERT_TRUE(policy->Save(dir + "/ckpt").ok());
  std::ofstream(dir + "/ckpt/weights.pt", std::ios::trunc) << "garbage weights";
  auto fresh = Make("");
  s = fresh->Load(dir + "/ckpt");
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_THAT(s.message(), HasSubstr(dir + "/ckpt/weights.pt"));
}

TEST_F(PolicyBcTest, BadCallsAndObservations) {
  auto policy = Make("hidden_sizes = [16]\nepochs = 1\n");
  ASSERT_TRUE(policy);
  Observation obs{std::vector<double>(39, 0.1), {}};
  EXPECT_EQ(policy->Act(obs).status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(policy->Save(TempDir() + "/x").code(), StatusCode::kFailedPrecondition);
  RecordingMonitor monitor;
  ASSERT_TRUE(policy->Train(MakeEpisodes(2, 10, 10), nullptr, monitor).ok());
  EXPECT_EQ(policy->Act(obs).status().code(), StatusCode::kFailedPrecondition) << "no BeginEpisode yet";
  ASSERT_TRUE(policy->BeginEpisode(kTowards).ok());
  EXPECT_TRUE(policy->Act(obs).ok());

  // an episode begun before training acts once trained
  auto early = Make("hidden_sizes = [16]\nepochs = 1\n");
  ASSERT_TRUE(early->BeginEpisode(kAway).ok());
  EXPECT_EQ(early->Act(obs).status().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(early->Train(MakeEpisodes(2, 10, 10), nullptr, monitor).ok());
  EXPECT_TRUE(early->Act(obs).ok());

  auto s = policy->Act(Observation{std::vector<double>(38, 0.1), {}}).status();
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("38"));
  EXPECT_THAT(s.message(), HasSubstr("39"));
  Observation nan = obs;
  nan.state[4] = std::nan("");
  EXPECT_EQ(policy->Act(nan).status().code(), StatusCode::kInvalidArgument);
  nan.state[4] = INFINITY;
  EXPECT_EQ(policy->Act(nan).status().code(), StatusCode::kInvalidArgument);

  // training data without pairs, and with a NaN action
  EXPECT_EQ(policy->Train(EpisodeList{}, nullptr, monitor).code(), StatusCode::kInvalidArgument);
  EpisodeList bad = MakeEpisodes(2, 10, 11);
  std::vector<Episode> episodes = bad.episodes();
  episodes[1].actions[3][2] = std::nan("");
  s = policy->Train(EpisodeList(episodes), nullptr, monitor);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("episode 1"));
}

TEST_F(PolicyBcTest, RefusesOneBin) {
  auto config = Config::Parse("action_bins = 1\n");
  ASSERT_TRUE(config.ok());
  auto p = core::CreatePlugin<PolicyLearner>(registry_, *info_, *config, std::make_shared<QuietHost>());
  EXPECT_FALSE(p.ok());
  EXPECT_THAT(p.status().message(), HasSubstr("action_bins"));
}

TEST_F(PolicyBcTest, DeterministicGivenSeed) {
  EpisodeList demos = MakeEpisodes(6, 30, 12);
  auto train = [&](int seed) {
    auto policy = Make("hidden_sizes = [32, 32]\nepochs = 4\nbatch_size = 32\nseed = " + std::to_string(seed) + "\n");
    RecordingMonitor monitor;
    EXPECT_TRUE(policy->Train(demos, nullptr, monitor).ok());
    EXPECT_TRUE(policy->BeginEpisode(kAway).ok());
    std::vector<Action> actions;
    for (const auto& state : demos.episodes()[1].states) actions.push_back(*policy->Act(Observation{state, {}}));
    return actions;
  };
  auto a = train(3);
  EXPECT_EQ(a, train(3));
  EXPECT_NE(a, train(4));
}

}  // namespace
}  // namespace demogen
