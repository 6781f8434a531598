// labeler-idm through the real host, on synthetic videos whose actions are visible: a white
// square moved by (dx, dy), a dot on the bottom strip moved by dz, and a bar in the corner
// shown while the gripper is closed. It must learn them well above chance, label every
// transition and frame, round-trip its checkpoint and refuse what it cannot use.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/dynamics_labeler.h"
#include "idm_metrics.h"

namespace demogen::labeler_idm {
namespace {

using ::testing::HasSubstr;

constexpr int kSize = 32;       // frame side in pixels
constexpr int kActions = 40;    // per synthetic episode
constexpr double kMove = 0.8;   // |action| of a moving dimension (bin 0 or 2 of 3)
constexpr int kStep = 2;        // pixels per step at kMove

core::PluginRegistry& Registry() {
  static auto* registry = new core::PluginRegistry;
  return *registry;
}

const core::PluginInfo& Info() {
  static const core::PluginInfo* info = [] {
    auto infos = Registry().LoadLibrary(DEMOGEN_PLUGIN_DIR "/liblabeler-idm.so");
    if (!infos.ok() || infos->size() != 1) {
      std::fprintf(stderr, "cannot load labeler-idm: %s\n", infos.status().ToString().c_str());
      std::abort();
    }
    return infos->front();
  }();
  return *info;
}

// small enough to train in seconds on one thread
const char* kTestConfig = R"(
image_size = 32
window = 6
action_bins = 3
conv_channels = [16, 32]
model_dim = 64
layers = 1
heads = 4
feedforward_dim = 128
dropout = 0.0
epochs = 12
batch_size = 16
learning_rate = 0.001
train_stride = 2
noise_probability = 0.3
noise_amount = 0.005
patience = 4
threads = 1
)";

// the test config with the keys of `overrides` ("key = value" lines) replaced
Expected<std::shared_ptr<DynamicsLabeler>> MakeLabeler(const std::string& overrides = "") {
  std::string text;
  std::istringstream base(kTestConfig), extra(overrides);
  std::set<std::string> replaced;
  for (std::string line; std::getline(extra, line);) replaced.insert(line.substr(0, line.find(' ')));
  for (std::string line; std::getline(base, line);) {
    if (!replaced.count(line.substr(0, line.find(' ')))) text += line + "\n";
  }
  auto config = Config::Parse(text + overrides);
  if (!config.ok()) return config.status();
  return core::CreatePlugin<DynamicsLabeler>(Registry(), Info(), *config,
                                             std::make_shared<core::PluginHost>("t", "", ""));
}

void Fill(Image& img, int x0, int y0, int w, int h) {
  for (int y = y0; y < y0 + h; ++y) {
    for (int x = x0; x < x0 + w; ++x) {
      for (int c = 0; c < 3; ++c) img.pixels[(static_cast<size_t>(y) * img.width + x) * 3 + c] = 255;
    }
  }
}

struct Scene {
  int x, y, dot, grip;
};

Image Render(const Scene& s, int size) {
  Image img;
  img.width = img.height = size;
  img.channels = 3;
  img.pixels.assign(static_cast<size_t>(size) * size * 3, 0);
  Fill(img, s.x, s.y, 6, 6);            // the square: dx, dy
  Fill(img, s.dot, size - 4, 3, 3);     // the dot on the bottom strip: dz
  if (s.grip > 0) Fill(img, 1, 1, 5, 3);  // the bar: gripper closed
  return img;
}

// one episode: actions persist a few steps, a move that would leave the frame turns back
Episode Synthetic(uint64_t seed, int size = kSize, int actions = kActions) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, 2);
  std::bernoulli_distribution change(0.3), regrip(0.1);
  auto value = [&] { return (pick(rng) - 1) * kMove; };
  Scene s{1 + 2 * static_cast<int>(rng() % 10), 6 + 2 * static_cast<int>(rng() % 6), 1 + 2 * static_cast<int>(rng() % 10),
          (rng() & 1) ? 1 : -1};
  Action a = {value(), value(), value(), static_cast<double>(s.grip)};
  Episode e;
  e.task = {"synthetic-square", "synthetic", "move the square"};
  e.seed = seed;
  e.provenance = "synthetic";
  e.video.fps = 80;
  auto state = [&] {
    std::vector<double> v(39, 0.0);
    v[0] = s.x / double(size);
    v[1] = s.y / double(size);
    v[2] = s.dot / double(size);
    v[3] = s.grip;
    return v;
  };
  e.states.push_back(state());
  e.video.frames.push_back(Render(s, size));
  for (int t = 0; t < actions; ++t) {
    for (int d = 0; d < 3; ++d) {
      if (change(rng)) a[d] = value();
    }
    if (regrip(rng)) a[3] = -a[3];
    // bounce off the borders: the recorded action is the executed one
    auto bounce = [&](int pos, double& act, int lo, int hi) {
      const int step = static_cast<int>(std::lround(act / kMove)) * kStep;
      if (pos + step < lo || pos + step > hi) act = -act;
      return pos + static_cast<int>(std::lround(act / kMove)) * kStep;
    };
    s.x = bounce(s.x, a[0], 1, size - 7);
    s.y = bounce(s.y, a[1], 6, size - 11);
    s.dot = bounce(s.dot, a[2], 1, size - 4);
    s.grip = a[3] > 0 ? 1 : -1;
    e.actions.push_back(a);
    e.rewards.push_back(0);
    e.successes.push_back(0);
    e.states.push_back(state());
    e.video.frames.push_back(Render(s, size));
  }
  return e;
}

EpisodeList Episodes(uint64_t first_seed, int n) {
  EpisodeList list;
  for (int i = 0; i < n; ++i) list.push_back(Synthetic(first_seed + i));
  return list;
}

class RecordingMonitor final : public TrainingMonitor {
 public:
  explicit RecordingMonitor(int64_t stop_after_reports = -1) : stop_after_(stop_after_reports) {}
  void Report(int64_t done, int64_t total, const Metrics& metrics) override {
    ++reports;
    last_done = done;
    last_total = total;
    for (const auto& [name, value] : metrics) seen[name] = value;
  }
  bool StopRequested() const override { return stop_after_ >= 0 && reports >= stop_after_; }

  int64_t reports = 0, last_done = 0, last_total = 0;
  std::map<std::string, double> seen;

 private:
  int64_t stop_after_;
};

std::string TempPath(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / ("labeler_idm_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// a labeler trained on `train` episodes with `validation` ones, and its checkpoint
struct Trained {
  std::shared_ptr<DynamicsLabeler> labeler;
  std::string checkpoint;
  RecordingMonitor monitor;
  double seconds = 0;
};

std::unique_ptr<Trained> TrainOn(int train, int validation, const std::string& overrides, const std::string& name) {
  auto t = std::make_unique<Trained>();
  auto made = MakeLabeler(overrides);
  if (!made.ok()) {
    ADD_FAILURE() << "cannot create labeler-idm: " << made.status().ToString();
    return nullptr;
  }
  t->labeler = *made;
  EpisodeList train_set = Episodes(100, train), validation_set = Episodes(200, validation);
  const auto start = std::chrono::steady_clock::now();
  Status s = t->labeler->Train(train_set, &validation_set, t->monitor);
  t->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!s.ok()) {
    ADD_FAILURE() << "training failed: " << s.ToString();
    return nullptr;
  }
  t->checkpoint = TempPath(name);
  Status saved = t->labeler->Save(t->checkpoint);
  if (!saved.ok()) {
    ADD_FAILURE() << "save failed: " << saved.ToString();
    return nullptr;
  }
  return t;
}

// a briefly trained labeler for the tests of shapes, checkpoints and refusals (CTest runs every
// test in its own process, so this is trained once per test that uses it: keep it short)
Trained& TrainedOnce() {
  static std::unique_ptr<Trained> trained = TrainOn(4, 2, "epochs = 2\n", "brief.ckpt");
  if (trained == nullptr) std::abort();
  return *trained;
}

// trains with `overrides` on 40 synthetic episodes and checks held-out labels well above chance
void ExpectLearnsVisibleActions(const std::string& overrides, const std::string& name) {
  std::unique_ptr<Trained> trained = TrainOn(40, 4, overrides, name);
  ASSERT_NE(trained, nullptr);
  Trained& t = *trained;
  std::vector<Action> predicted, truth;
  double state_error = 0, state_baseline = 0;
  size_t states = 0;
  for (uint64_t seed = 300; seed < 306; ++seed) {
    Episode e = Synthetic(seed);
    auto labels = t.labeler->Label(e.video, "");
    ASSERT_TRUE(labels.ok()) << labels.status().ToString();
    ASSERT_EQ(labels->actions.size(), e.actions.size());
    ASSERT_EQ(labels->states.size(), e.states.size());
    predicted.insert(predicted.end(), labels->actions.begin(), labels->actions.end());
    truth.insert(truth.end(), e.actions.begin(), e.actions.end());
    for (size_t f = 0; f < e.states.size(); ++f) {
      ASSERT_EQ(labels->states[f].size(), 39u);
      state_error += std::abs(labels->states[f][0] - e.states[f][0]);
      state_baseline += std::abs(0.4 - e.states[f][0]);
      ++states;
    }
  }
  auto m = CompareActions(predicted, truth, 3);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  std::cout << "trained in " << t.seconds << " s; held-out synthetic episodes, " << m->ToString()
            << "  state x MAE " << state_error / states << " (constant guess " << state_baseline / states << ")\n"
            << "  last report: loss " << t.monitor.seen["loss"] << ", val_loss " << t.monitor.seen["val_loss"]
            << ", val_bin_accuracy " << t.monitor.seen["val_bin_accuracy"] << ", samples_per_s "
            << t.monitor.seen["samples_per_s"] << "\n";
  // chance is about 1/3 for dx, dy, dz and 1/2 for the grip
  EXPECT_GT(m->bin_accuracy[0], 0.85);
  EXPECT_GT(m->bin_accuracy[1], 0.85);
  EXPECT_GT(m->bin_accuracy[2], 0.7);
  EXPECT_GT(m->bin_accuracy[3], 0.9);
  EXPECT_LT(state_error, 0.5 * state_baseline);

  // and it told the monitor how it went
  EXPECT_GT(t.monitor.reports, 0);
  EXPECT_GT(t.monitor.last_total, 0);
  EXPECT_LE(t.monitor.last_done, t.monitor.last_total);
  for (const char* metric : {"loss", "val_loss", "bin_accuracy", "val_bin_accuracy", "samples_per_s"}) {
    EXPECT_TRUE(t.monitor.seen.count(metric)) << metric << " was never reported";
  }
}

TEST(LabelerIdmTest, LearnsVisibleActionsWellAboveChance) { ExpectLearnsVisibleActions("", "idm.ckpt"); }

// the spatial soft-argmax encoder on (frame, next - frame) inputs learns them too, round-trips
// its checkpoint, and a labeler configured with the other encoder or input refuses it
TEST(LabelerIdmTest, KeypointEncoderOnMotionInputLearnsAndIsTellable) {
  const std::string keypoints = "encoder = \"keypoints\"\nmotion_input = true\n";
  ExpectLearnsVisibleActions(keypoints + "epochs = 6\n", "keypoints.ckpt");
  const std::string checkpoint = TempPath("keypoints.ckpt");
  auto same = MakeLabeler(keypoints);
  ASSERT_TRUE(same.ok()) << same.status().ToString();
  ASSERT_TRUE((*same)->Load(checkpoint).ok());
  auto flatten = MakeLabeler("motion_input = true\n");
  ASSERT_TRUE(flatten.ok());
  Status s = (*flatten)->Load(checkpoint);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("encoder \"keypoints\""));
  EXPECT_THAT(s.message(), HasSubstr("encoder \"flatten\""));
  auto still = MakeLabeler("encoder = \"keypoints\"\n");
  ASSERT_TRUE(still.ok());
  EXPECT_THAT((*still)->Load(checkpoint).message(), HasSubstr("motion_input true"));
}

TEST(LabelerIdmTest, GrayFramesWithStridedMotionLearnAndAreTellable) {
  const std::string gray = "preprocess = \"gray\"\nmotion_input = true\nmotion_stride = 3\n";
  ExpectLearnsVisibleActions(gray + "epochs = 6\n", "gray.ckpt");
  const std::string checkpoint = TempPath("gray.ckpt");
  auto same = MakeLabeler(gray);
  ASSERT_TRUE(same.ok()) << same.status().ToString();
  ASSERT_TRUE((*same)->Load(checkpoint).ok());
  auto canny = MakeLabeler("motion_input = true\nmotion_stride = 3\n");
  ASSERT_TRUE(canny.ok());
  Status s = (*canny)->Load(checkpoint);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("preprocess \"gray\""));
  EXPECT_THAT(s.message(), HasSubstr("preprocess \"canny\""));
  auto next_frame = MakeLabeler("preprocess = \"gray\"\nmotion_input = true\n");
  ASSERT_TRUE(next_frame.ok());
  s = (*next_frame)->Load(checkpoint);
  EXPECT_THAT(s.message(), HasSubstr("motion_stride 3"));
  EXPECT_THAT(s.message(), HasSubstr("motion_stride 1"));
}

// per-dimension bin accuracy of `t` on held-out forward episodes
std::vector<double> HeldOutAccuracy(Trained& t) {
  std::vector<Action> predicted, truth;
  for (uint64_t seed = 300; seed < 306; ++seed) {
    Episode e = Synthetic(seed);
    auto labels = t.labeler->Label(e.video, "");
    if (!labels.ok()) {
      ADD_FAILURE() << labels.status().ToString();
      return {};
    }
    predicted.insert(predicted.end(), labels->actions.begin(), labels->actions.end());
    truth.insert(truth.end(), e.actions.begin(), e.actions.end());
  }
  auto m = CompareActions(predicted, truth, 3);
  if (!m.ok()) {
    ADD_FAILURE() << m.status().ToString();
    return {};
  }
  std::cout << m->ToString();
  return m->bin_accuracy;
}

TEST(LabelerIdmTest, ReversedWindowsTeachTheForwardMotion) {
  // trained on backwards windows only: with the deltas negated it labels forward videos right,
  // without (the reversed motion labelled with the forward action) it learns the opposite
  const std::string backwards = "reverse_probability = 1.0\nepochs = 8\n";
  std::unique_ptr<Trained> negated = TrainOn(40, 4, backwards, "reversed.ckpt");
  ASSERT_NE(negated, nullptr);
  std::vector<double> right = HeldOutAccuracy(*negated);
  ASSERT_EQ(right.size(), 4u);
  for (int d = 0; d < 3; ++d) EXPECT_GT(right[d], 0.8) << "dimension " << d;
  std::unique_ptr<Trained> kept = TrainOn(40, 4, backwards + "reverse_negates = []\n", "unnegated.ckpt");
  ASSERT_NE(kept, nullptr);
  std::vector<double> wrong = HeldOutAccuracy(*kept);
  ASSERT_EQ(wrong.size(), 4u);
  for (int d = 0; d < 2; ++d) EXPECT_LT(wrong[d], 0.5) << "dimension " << d;
  EXPECT_THAT(MakeLabeler("reverse_negates = [-1]\n").status().message(), HasSubstr("reverse_negates: -1"));
}

TEST(LabelerIdmTest, LabelsEveryTransitionAndFrameOfAnyLength) {
  Trained& t = TrainedOnce();
  for (int actions : {0, 1, 3, 5, 6, 23}) {  // shorter than, equal to and longer than the window
    Episode e = Synthetic(7, kSize, actions);
    auto labels = t.labeler->Label(e.video, "{\"ignored\": true}");
    ASSERT_TRUE(labels.ok()) << actions << " actions: " << labels.status().ToString();
    EXPECT_EQ(labels->actions.size(), static_cast<size_t>(actions));
    EXPECT_EQ(labels->states.size(), static_cast<size_t>(actions + 1));
    for (const Action& a : labels->actions) {
      ASSERT_EQ(a.size(), 4u);
      for (double v : a) EXPECT_TRUE(v >= -1 && v <= 1) << v;
    }
  }
}

TEST(LabelerIdmTest, SaveThenLoadGivesIdenticalLabels) {
  Trained& t = TrainedOnce();
  auto fresh = MakeLabeler();
  ASSERT_TRUE(fresh.ok()) << fresh.status().ToString();
  ASSERT_TRUE((*fresh)->Load(t.checkpoint).ok());
  Episode e = Synthetic(400);
  auto a = t.labeler->Label(e.video, "");
  auto b = (*fresh)->Label(e.video, "");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->actions, b->actions);
  EXPECT_EQ(a->states, b->states);
}

TEST(LabelerIdmTest, LoadRefusesAnotherBinCountOrWindowNamingBoth) {
  Trained& t = TrainedOnce();
  auto bins = MakeLabeler("action_bins = 256\n");
  ASSERT_TRUE(bins.ok());
  Status s = (*bins)->Load(t.checkpoint);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(t.checkpoint));
  EXPECT_THAT(s.message(), HasSubstr("action_bins 3"));
  EXPECT_THAT(s.message(), HasSubstr("action_bins 256"));

  auto window = MakeLabeler("window = 12\n");
  ASSERT_TRUE(window.ok());
  s = (*window)->Load(t.checkpoint);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(t.checkpoint));
  EXPECT_THAT(s.message(), HasSubstr("window 6"));
  EXPECT_THAT(s.message(), HasSubstr("window 12"));

  auto width = MakeLabeler("model_dim = 32\n");
  ASSERT_TRUE(width.ok());
  EXPECT_THAT((*width)->Load(t.checkpoint).message(), HasSubstr("model_dim 64"));
  // a refused Load leaves the labeler without a model
  EXPECT_EQ((*width)->Label(Synthetic(1).video, "").status().code(), StatusCode::kFailedPrecondition);
}

TEST(LabelerIdmTest, LoadRefusesGarbageAndTruncatedFilesNamingThePath) {
  auto labeler = MakeLabeler();
  ASSERT_TRUE(labeler.ok());
  const std::string garbage = TempPath("garbage.ckpt");
  std::ofstream(garbage) << "this is not a checkpoint\n";
  Status s = (*labeler)->Load(garbage);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr(garbage));

  // the right header with its weights cut short
  Trained& t = TrainedOnce();
  std::ifstream in(t.checkpoint, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string truncated = TempPath("truncated.ckpt");
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() - bytes.size() / 3);
  s = (*labeler)->Load(truncated);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.ToString();
  EXPECT_THAT(s.message(), HasSubstr(truncated));

  const std::string missing = TempPath("missing.ckpt");
  s = (*labeler)->Load(missing);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_THAT(s.message(), HasSubstr(missing));
}

TEST(LabelerIdmTest, RefusesEmptyAndWrongSizedVideos) {
  Trained& t = TrainedOnce();
  EXPECT_EQ(t.labeler->Label(Video{}, "").status().code(), StatusCode::kInvalidArgument);
  // the model was trained on 32x32 frames
  auto bigger = t.labeler->Label(Synthetic(1, 48, 10).video, "");
  EXPECT_EQ(bigger.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bigger.status().message(), HasSubstr("48x48"));
  EXPECT_THAT(bigger.status().message(), HasSubstr("32x32"));
  // frames of different sizes, and a pixel buffer that does not match its size
  Video mixed = Synthetic(1, kSize, 4).video;
  mixed.frames[2] = Synthetic(1, 48, 0).video.frames[0];
  EXPECT_EQ(t.labeler->Label(mixed, "").status().code(), StatusCode::kInvalidArgument);
  Video short_buffer = Synthetic(1, kSize, 4).video;
  short_buffer.frames[1].pixels.resize(10);
  EXPECT_EQ(t.labeler->Label(short_buffer, "").status().code(), StatusCode::kInvalidArgument);
  // an empty video is refused even before training
  auto untrained = MakeLabeler();
  ASSERT_TRUE(untrained.ok());
  EXPECT_EQ((*untrained)->Label(Video{}, "").status().code(), StatusCode::kInvalidArgument);
}

TEST(LabelerIdmTest, UntrainedLabelerRefusesToLabelOrSave) {
  auto labeler = MakeLabeler();
  ASSERT_TRUE(labeler.ok());
  auto labels = (*labeler)->Label(Synthetic(1).video, "");
  EXPECT_EQ(labels.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(labels.status().message(), HasSubstr("Train it or Load a checkpoint"));
  EXPECT_EQ((*labeler)->Save(TempPath("never.ckpt")).code(), StatusCode::kFailedPrecondition);
}

TEST(LabelerIdmTest, StopRequestedEndsTrainingWithOk) {
  EpisodeList train = Episodes(100, 4);
  // asked to stop before the first step: OK, and still nothing to label with
  auto labeler = MakeLabeler();
  ASSERT_TRUE(labeler.ok());
  RecordingMonitor stop_now(0);
  EXPECT_TRUE((*labeler)->Train(train, nullptr, stop_now).ok());
  EXPECT_EQ((*labeler)->Label(Synthetic(1).video, "").status().code(), StatusCode::kFailedPrecondition);
  // asked to stop after the first report (report_every = 2 steps): OK, and it labels
  auto stopped = MakeLabeler("report_every = 2\nepochs = 1000\n");
  ASSERT_TRUE(stopped.ok());
  RecordingMonitor stop_soon(1);
  EXPECT_TRUE((*stopped)->Train(train, nullptr, stop_soon).ok());
  EXPECT_EQ(stop_soon.reports, 1);
  EXPECT_EQ(stop_soon.last_done, 2);
  EXPECT_TRUE((*stopped)->Label(Synthetic(1).video, "").ok());
}

TEST(LabelerIdmTest, TrainRefusesEpisodesWithoutVideoOrActions) {
  auto labeler = MakeLabeler();
  ASSERT_TRUE(labeler.ok());
  RecordingMonitor monitor;
  Episode no_video = Synthetic(1);
  no_video.video = Video{};
  Status s = (*labeler)->Train(EpisodeList({Synthetic(2), no_video}), nullptr, monitor);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("episode 1 (synthetic-square, seed 1) has no video"));
  Episode no_actions = Synthetic(3);
  no_actions.actions.clear();
  s = (*labeler)->Train(EpisodeList({no_actions}), nullptr, monitor);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("no actions"));
  EXPECT_EQ((*labeler)->Train(EpisodeList(), nullptr, monitor).code(), StatusCode::kInvalidArgument);
}

TEST(LabelerIdmTest, ContinuousActionsTrainWithMse) {
  auto labeler = MakeLabeler("action_bins = 0\nepochs = 6\nstate_loss_weight = 0.0\n");
  ASSERT_TRUE(labeler.ok());
  RecordingMonitor monitor;
  EpisodeList train = Episodes(100, 12);
  ASSERT_TRUE((*labeler)->Train(train, nullptr, monitor).ok());
  EXPECT_TRUE(monitor.seen.count("mae"));
  std::vector<Action> predicted, truth;
  for (uint64_t seed = 300; seed < 303; ++seed) {
    Episode e = Synthetic(seed);
    auto labels = (*labeler)->Label(e.video, "");
    ASSERT_TRUE(labels.ok()) << labels.status().ToString();
    EXPECT_TRUE(labels->states.empty());  // no state head
    predicted.insert(predicted.end(), labels->actions.begin(), labels->actions.end());
    truth.insert(truth.end(), e.actions.begin(), e.actions.end());
  }
  auto m = CompareActions(predicted, truth, 3);
  ASSERT_TRUE(m.ok());
  std::cout << "continuous, 6 epochs: " << m->ToString();
  // guessing 0 everywhere has an MAE of about 0.53 on dx, dy
  EXPECT_LT(m->mae[0], 0.35);
  EXPECT_LT(m->mae[1], 0.35);
}

}  // namespace
}  // namespace demogen::labeler_idm
