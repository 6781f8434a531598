// labeler-pose through the real host, on synthetic videos of a hand seen through a real camera
// model: a disc drawn where the hand projects, its radius shrinking with depth, its colour with
// the gripper openness, moved by a mocap-and-lag model of MetaWorld's hand under P-controller
// reaches. It must find the disc, lift it to the world, recover the actions' directions well
// above chance, round-trip its checkpoint, and refuse videos it cannot place in the world. The
// pose oracle must read the recorded trajectory and refuse a video without one. The torch-free
// trajectory pieces (hand_track.h) are tested directly.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "demogen/camera_model.h"
#include "demogen/core/host.h"
#include "demogen/core/plugin_registry.h"
#include "demogen/dynamics_labeler.h"
#include "hand_track.h"

namespace demogen::labeler_pose {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int kSize = 48;      // frame side in pixels
constexpr int kActions = 60;   // per synthetic episode

core::PluginRegistry& Registry() {
  static auto* registry = new core::PluginRegistry;
  return *registry;
}

// labeler-pose or labeler-pose-oracle, both from the one library
const core::PluginInfo& Info(const std::string& name) {
  static const std::vector<const core::PluginInfo*> infos = [] {
    auto loaded = Registry().LoadLibrary(DEMOGEN_PLUGIN_DIR "/liblabeler-pose.so");
    if (!loaded.ok() || loaded->size() != 2) {
      std::fprintf(stderr, "cannot load labeler-pose: %s\n", loaded.status().ToString().c_str());
      std::abort();
    }
    return *loaded;
  }();
  for (const core::PluginInfo* info : infos) {
    if (info->name == name) return *info;
  }
  std::fprintf(stderr, "no plugin %s in liblabeler-pose.so\n", name.c_str());
  std::abort();
}

// small enough to train in seconds on one thread
const char* kTestConfig = R"(
image_size = 48
channels = 8
frame_stride = 1
batch_size = 16
epochs = 40
shift = 4
heatmap_sigma = 2.0
window = 3
smooth = 1
response_hidden = 64
response_epochs = 30
lateral_noise_cm = 0.1
depth_noise_cm = 0.5
patience = 0
report_every = 20
)";

Expected<std::shared_ptr<DynamicsLabeler>> MakeLabeler(const std::string& name, const std::string& extra = "") {
  auto config = Config::Parse(std::string(kTestConfig) + extra);
  if (!config.ok()) return config.status();
  return core::CreatePlugin<DynamicsLabeler>(Registry(), Info(name), *config, std::make_shared<core::PluginHost>("t", "", ""));
}

Camera TestCamera() {
  Camera c;
  c.width = c.height = kSize;
  return c;
}

// the hand as a disc: radius ~ 1 / depth, red channel the openness, over a fixed gradient
Image Render(const CameraModel& camera, const Vec3& hand, double openness) {
  Image img;
  img.width = img.height = kSize;
  img.channels = 3;
  img.pixels.resize(static_cast<size_t>(kSize) * kSize * 3);
  const Projection p = camera.Project(hand);
  const double radius = 3.0 * 1.25 / p.depth;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      uint8_t* px = &img.pixels[(static_cast<size_t>(y) * kSize + x) * 3];
      const double d = std::hypot(x + 0.5 - p.u, y + 0.5 - p.v);
      const double cover = std::clamp(radius + 0.5 - d, 0.0, 1.0);  // anti-aliased edge
      const double bg[3] = {60.0 + x, 40.0 + 2 * y, 90.0};
      const double fg[3] = {80 + 170 * openness, 240, 240};
      for (int c = 0; c < 3; ++c) px[c] = static_cast<uint8_t>(bg[c] * (1 - cover) + fg[c] * cover);
    }
  }
  return img;
}

// one episode of reaches to random targets: the mocap moves 1 cm per unit action, the hand
// follows it with a lag, the gripper toggles and its openness follows
Episode Synthetic(uint64_t seed, bool with_camera = true) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(-0.2, 0.2), y(0.5, 0.8), z(0.1, 0.3);
  const Camera cam = TestCamera();
  const CameraModel camera(cam);
  Vec3 mocap{x(rng), y(rng), z(rng)}, hand = mocap, target{x(rng), y(rng), z(rng)};
  double grip = -1, openness = 1;
  Episode e;
  e.task = {"synthetic-reach", "synthetic", "reach the point"};
  e.seed = seed;
  e.provenance = "expert";
  e.video.fps = 80;
  if (with_camera) e.video.camera = cam;
  for (int t = 0; t < kActions; ++t) {
    if (t % 20 == 19) target = {x(rng), y(rng), z(rng)}, grip = -grip;
    std::vector<double> state(39, 0.0);
    for (int a = 0; a < 3; ++a) state[a] = hand[a];
    state[3] = openness;
    e.states.push_back(state);
    e.video.frames.push_back(Render(camera, hand, openness));
    Action action(4);
    for (int a = 0; a < 3; ++a) action[a] = std::clamp(10.0 * (target[a] - hand[a]), -1.0, 1.0);
    action[3] = grip;
    e.actions.push_back(action);
    for (int a = 0; a < 3; ++a) {
      mocap[a] += 0.01 * action[a];
      hand[a] += 0.5 * (mocap[a] - hand[a]);
    }
    openness = std::clamp(openness - 0.1 * grip, 0.3, 1.0);
  }
  return e;
}

EpisodeList Episodes(uint64_t first, int n) {
  EpisodeList list;
  for (int i = 0; i < n; ++i) list.push_back(Synthetic(first + static_cast<uint64_t>(i)));
  return list;
}

class Monitor final : public TrainingMonitor {
 public:
  void Report(int64_t, int64_t, const Metrics&) override {}
  bool StopRequested() const override { return false; }
};

int Class(double a) { return a < -0.1 ? 0 : (a > 0.1 ? 2 : 1); }

// agreement of the labels with the executed actions, per dimension
std::vector<double> Agreement(const Labels& labels, const Episode& truth) {
  std::vector<double> agree(4, 0);
  for (size_t t = 0; t + 1 < truth.actions.size(); ++t) {
    for (int d = 0; d < 4; ++d) agree[d] += Class(labels.actions[t][d]) == Class(truth.actions[t][d]);
  }
  for (double& a : agree) a /= static_cast<double>(truth.actions.size() - 1);
  return agree;
}

// the episode as a video to label: its frames (one per state) with its camera
Video VideoOf(const Episode& e) { return e.video; }

TEST(HandTrackTest, LiftInvertsTheCameraAndSmoothAverages) {
  const CameraModel camera(TestCamera());
  std::vector<HandDetection> detections;
  const std::vector<Vec3> truth = {{0, 0.6, 0.2}, {0.1, 0.7, 0.25}, {-0.1, 0.5, 0.1}};
  for (const Vec3& p : truth) {
    Projection q = camera.Project(p);
    detections.push_back({q.u, q.v, q.depth, 0.5});
  }
  HandTrack track = Lift(detections, camera);
  for (size_t i = 0; i < truth.size(); ++i) {
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(track.positions[i][a], truth[i][a], 1e-9);
  }
  HandTrack smooth = Smooth(track, 1);
  // the middle frame is the mean of all three; the first repeats itself once
  EXPECT_NEAR(smooth.positions[1][0], 0.0, 1e-12);
  EXPECT_NEAR(smooth.positions[0][0], (0 + 0 + 0.1) / 3, 1e-12);
  EXPECT_EQ(Smooth(track, 0).positions, track.positions);
}

TEST(HandTrackTest, HiddenFramesAreInterpolatedFromTheSeenOnes) {
  std::vector<HandDetection> d(6);
  for (size_t i = 0; i < d.size(); ++i) d[i] = {10.0 * static_cast<double>(i), 0, 1.0, 1.0, 0.9};
  d[0].confidence = 0.1;                       // hidden at the start: the first seen frame repeats
  d[2].confidence = d[3].confidence = 0.2;    // hidden between frames 1 and 4
  d[2].u = d[3].u = 500;                      // where a hidden hand was "found"
  EXPECT_EQ(FillHidden(d, 0.5), 3u);
  EXPECT_DOUBLE_EQ(d[0].u, 10);
  EXPECT_DOUBLE_EQ(d[2].u, 20);
  EXPECT_DOUBLE_EQ(d[3].u, 30);
  EXPECT_DOUBLE_EQ(d[5].u, 50);
  // no frame seen: nothing to interpolate from, nothing changed
  std::vector<HandDetection> none(3, HandDetection{7, 7, 1, 1, 0.1});
  EXPECT_EQ(FillHidden(none, 0.5), 3u);
  EXPECT_DOUBLE_EQ(none[1].u, 7);
  // min_confidence 0 trusts every frame
  std::vector<HandDetection> all(3, HandDetection{7, 7, 1, 1, 0.0});
  EXPECT_EQ(FillHidden(all, 0.0), 0u);
}

TEST(HandTrackTest, MirroredNegatesTheChosenHorizontalAxesOnly) {
  HandTrack track;
  track.positions = {{0.1, 0.6, 0.2}, {-0.05, 0.7, 0.3}};
  track.openness = {0.4, 0.9};
  HandTrack x = Mirrored(track, -1, 1), xy = Mirrored(track, -1, -1), none = Mirrored(track, 1, 1);
  EXPECT_EQ(none.positions, track.positions);
  EXPECT_DOUBLE_EQ(x.positions[0][0], -0.1);
  EXPECT_DOUBLE_EQ(x.positions[0][1], 0.6);
  EXPECT_DOUBLE_EQ(xy.positions[1][0], 0.05);
  EXPECT_DOUBLE_EQ(xy.positions[1][1], -0.7);
  EXPECT_DOUBLE_EQ(xy.positions[1][2], 0.3);  // z (gravity's axis) is never mirrored
  EXPECT_EQ(xy.openness, track.openness);
}

TEST(HandTrackTest, FeaturesAreRelativeCentimetresThenOpenness) {
  HandTrack track;
  for (int t = 0; t < 5; ++t) {
    track.positions.push_back({0.01 * t, 0, 0});
    track.openness.push_back(0.1 * t);
  }
  const ResponseShape window{.window = 1};
  ASSERT_EQ(ResponseFeatureCount(window), 16);
  std::vector<float> f(16);
  ResponseFeatures(track, window, 0, f.data());
  // frames -1 (clamped to 0), 0, 1, 2 relative to frame 0, x in cm
  EXPECT_FLOAT_EQ(f[0], 0);
  EXPECT_FLOAT_EQ(f[3], 0);
  EXPECT_FLOAT_EQ(f[6], 1);
  EXPECT_FLOAT_EQ(f[9], 2);
  EXPECT_FLOAT_EQ(f[12], 0);
  EXPECT_FLOAT_EQ(f[15], 0.2f);
}

TEST(HandTrackTest, HistoryFramesShowHowTheHandCameToWhereItIs) {
  // the hand moves +z by 1 cm a frame for 20 frames, then stops dead (blocked)
  HandTrack track;
  for (int t = 0; t < 40; ++t) {
    track.positions.push_back({0, 0, 0.01 * std::min(t, 20)});
    track.openness.push_back(1);
  }
  const ResponseShape shape{.window = 1, .history = 3, .history_stride = 5};
  ASSERT_EQ(ResponseFeatureCount(shape), 16 + 9);
  std::vector<float> f(25);
  ResponseFeatures(track, shape, 30, f.data());
  // the window sees a hand at rest ...
  for (int j = 0; j < 4; ++j) EXPECT_FLOAT_EQ(f[3 * j + 2], 0) << j;
  // ... the history frames 30 - 1 - 5k (24, 19, 14) that it arrived moving up: 0, -1, -6 cm
  EXPECT_FLOAT_EQ(f[16 + 2], 0);
  EXPECT_FLOAT_EQ(f[16 + 5], -1);
  EXPECT_FLOAT_EQ(f[16 + 8], -6);
  // before the track's start the first frame repeats
  ResponseFeatures(track, shape, 2, f.data());
  EXPECT_FLOAT_EQ(f[16 + 8], -2);
  // a mirror flips x and y of every position, history included, never z or the openness
  const std::vector<float> sign = ResponseMirror(shape, -1, 1);
  ASSERT_EQ(sign.size(), 25u);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(sign[3 * j], -1) << j;
  for (int k = 0; k < 3; ++k) EXPECT_EQ(sign[16 + 3 * k], -1) << k;
  for (int k = 0; k < 3; ++k) EXPECT_EQ(sign[16 + 3 * k + 1], 1) << k;
  for (int j = 12; j < 16; ++j) EXPECT_EQ(sign[j], 1) << j;
  EXPECT_EQ(ResponseMirror(shape, 1, -1)[16 + 4], -1);
}

TEST(HandTrackTest, DetectionNoiseFollowsTheViewDirection) {
  const CameraModel camera(TestCamera());
  HandTrack track;
  for (int t = 0; t < 2000; ++t) {
    track.positions.push_back({0, 0.6, 0.2});
    track.openness.push_back(1);
  }
  std::mt19937_64 rng(1);
  HandTrack noisy = AddDetectionNoise(track, camera, /*lateral_cm=*/0, /*depth_cm=*/2, rng);
  double along = 0, across = 0;
  for (const Vec3& p : noisy.positions) {
    Vec3 d{p[0], p[1] - 0.6, p[2] - 0.2};
    const double f = d[0] * camera.forward()[0] + d[1] * camera.forward()[1] + d[2] * camera.forward()[2];
    along += f * f;
    across += d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - f * f;
  }
  EXPECT_NEAR(std::sqrt(along / 2000) * 100, 2.0, 0.2);
  EXPECT_LT(across, 1e-12);
}

// the stationary spread, lag-1 and lag-25 correlations of a series
std::array<double, 3> DriftStatistics(const std::vector<double>& v) {
  double var = 0, lag1 = 0, lag25 = 0;
  for (size_t t = 0; t < v.size(); ++t) {
    var += v[t] * v[t];
    if (t >= 1) lag1 += v[t] * v[t - 1];
    if (t >= 25) lag25 += v[t] * v[t - 25];
  }
  return {std::sqrt(var / static_cast<double>(v.size())), lag1 / var, lag25 / var};
}

TEST(HandTrackTest, SceneBiasDriftsSlowlyAlongTheViewAndInTheOpenness) {
  const CameraModel camera(TestCamera());
  HandTrack track;
  for (int t = 0; t < 20000; ++t) {
    track.positions.push_back({0, 0.6, 0.2});
    track.openness.push_back(0.5);
  }
  std::mt19937_64 rng(3);
  HandTrack biased = AddSceneBias(track, camera, /*drift_cm=*/2, /*drift_frames=*/25, /*openness_sd=*/0, rng);
  std::vector<double> along;
  double across = 0;
  for (const Vec3& p : biased.positions) {
    Vec3 d{p[0], p[1] - 0.6, p[2] - 0.2};
    const double f = d[0] * camera.forward()[0] + d[1] * camera.forward()[1] + d[2] * camera.forward()[2];
    along.push_back(f * 100);
    across += d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - f * f;
  }
  const std::array<double, 3> depth = DriftStatistics(along);  // spread, lag-1 and lag-25 correlation
  EXPECT_NEAR(depth[0], 2.0, 0.3);
  EXPECT_GT(depth[1], 0.93);                    // a drift, not per-frame noise: exp(-1/25) = 0.96
  EXPECT_NEAR(depth[2], std::exp(-1.0), 0.1);  // the correlation falls to 1/e over drift_frames
  EXPECT_LT(across, 1e-12);
  for (double o : biased.openness) EXPECT_DOUBLE_EQ(o, 0.5);

  // the openness drifts alike; the positions stay without a depth drift
  HandTrack opened = AddSceneBias(track, camera, /*drift_cm=*/0, /*drift_frames=*/25, /*openness_sd=*/0.1, rng);
  std::vector<double> open;
  for (size_t t = 0; t < opened.size(); ++t) {
    open.push_back(opened.openness[t] - 0.5);
    EXPECT_EQ(opened.positions[t], track.positions[t]);
  }
  const std::array<double, 3> opening = DriftStatistics(open);
  EXPECT_NEAR(opening[0], 0.1, 0.015);
  EXPECT_GT(opening[1], 0.93);
  EXPECT_NEAR(opening[2], std::exp(-1.0), 0.1);
}

TEST(HandTrackTest, MocapOffsetsAndTheTrackingActionsInvertEachOther) {
  // the synthetic episode's hand follows a mocap that moves 1 cm per unit action, with a lag
  const Episode e = Synthetic(7);
  const HandTrack track = TrackOfStates(e.states);
  const std::vector<Vec3> offsets = MocapOffsets(track, track, e.actions, /*max_cm=*/100);
  ASSERT_EQ(offsets.size(), e.actions.size());
  // the first action moves the mocap from the resting hand by 1 cm per unit
  EXPECT_NEAR(offsets[0][0], e.actions[0][0], 1e-9);
  const std::vector<Vec3> actions = ActionsTrackingMocap(track, offsets);
  ASSERT_EQ(actions.size(), e.actions.size());
  for (size_t t = 0; t < actions.size(); ++t) {
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(actions[t][a], e.actions[t][a], 1e-9) << t << " " << a;
  }

  // a hand held against a part: the mocap runs ahead, the lead is clamped and then stays
  HandTrack held;
  std::vector<Action> push;
  for (int t = 0; t < 30; ++t) {
    held.positions.push_back({0, 0.6, 0.2});
    held.openness.push_back(1);
    push.push_back({0, 0, -1, 0});
  }
  const std::vector<Vec3> lead = MocapOffsets(held, held, push, /*max_cm=*/3);
  EXPECT_NEAR(lead[1][2], -2, 1e-9);
  EXPECT_NEAR(lead[29][2], -3, 1e-9);
  const std::vector<Vec3> pushed = ActionsTrackingMocap(held, lead);
  EXPECT_NEAR(pushed[0][2], -1, 1e-9);   // the labels push until the lead is there ...
  EXPECT_NEAR(pushed[2][2], -1, 1e-9);
  EXPECT_NEAR(pushed[10][2], 0, 1e-9);   // ... and hold it
  double sum = 0;
  for (const Vec3& a : pushed) sum += a[2];
  EXPECT_NEAR(sum, -3, 1e-9);

  // taken on a track read with an error, the lead is the true mocap's on that track: the read
  // hand plus the lead is the true mocap, so the tracking actions are the true ones again
  HandTrack seen = track;
  for (size_t t = 0; t < seen.size(); ++t) seen.positions[t][2] += 0.004 * std::sin(0.7 * static_cast<double>(t));
  const std::vector<Vec3> on_seen = MocapOffsets(track, seen, e.actions, /*max_cm=*/100);
  for (size_t t = 0; t < on_seen.size(); ++t) {
    EXPECT_NEAR(on_seen[t][2], offsets[t][2] - 0.4 * std::sin(0.7 * static_cast<double>(t)), 1e-9) << t;
  }
  const std::vector<Vec3> from_seen = ActionsTrackingMocap(seen, on_seen);
  for (size_t t = 1; t < from_seen.size(); ++t) EXPECT_NEAR(from_seen[t][2], e.actions[t][2], 1e-9) << t;

  // an error of 0.5 cm in every offset moves the actions once: their sum, the labelled motion,
  // ends 0.5 cm from the true one however long the video, where per-step errors would add up
  std::vector<Vec3> off_by = offsets;
  for (Vec3& o : off_by) o[1] += 0.5;
  const std::vector<Vec3> shifted = ActionsTrackingMocap(track, off_by);
  double true_sum = 0, shifted_sum = 0;
  for (size_t t = 0; t < shifted.size(); ++t) true_sum += e.actions[t][1], shifted_sum += shifted[t][1];
  EXPECT_NEAR(shifted_sum - true_sum, 0.5, 1e-6);
}

// labeler-pose of the test config plus `extra`, trained on ten synthetic episodes (two for
// validation), and its labels of a held-out one
struct Trained {
  std::shared_ptr<DynamicsLabeler> labeler;
  EpisodeList train, validation;
  Episode held_out;
  Expected<Labels> labels = Labels{};
};

void TrainAndLabel(const std::string& extra, Trained* out) {
  auto labeler = MakeLabeler("labeler-pose", extra);
  ASSERT_TRUE(labeler.ok()) << labeler.status().ToString();
  out->labeler = *labeler;
  out->train = Episodes(1, 10);
  out->validation = Episodes(100, 2);
  Monitor monitor;
  Status trained = out->labeler->Train(out->train, &out->validation, monitor);
  ASSERT_TRUE(trained.ok()) << trained.ToString();
  out->held_out = Synthetic(500);
  out->labels = out->labeler->Label(VideoOf(out->held_out), "");
  ASSERT_TRUE(out->labels.ok()) << out->labels.status().ToString();
  ASSERT_EQ(out->labels->actions.size(), out->held_out.video.frames.size() - 1);
  ASSERT_EQ(out->labels->states.size(), out->held_out.video.frames.size());
}

TEST(LabelerPoseTest, MocapTargetLabelsEndWhereTheTrackedHandEnds) {
  Trained t;
  ASSERT_NO_FATAL_FAILURE(TrainAndLabel("", &t));  // the default target: the mocap's lead on the hand
  const auto& labeler = t.labeler;
  const auto& labels = t.labels;
  const Episode& held_out = t.held_out;
  const std::vector<double> agree = Agreement(*labels, held_out);
  std::printf("[ measured ] mocap target agreement x %.2f y %.2f z %.2f grip %.2f\n", agree[0], agree[1], agree[2], agree[3]);
  for (int d = 0; d < 3; ++d) EXPECT_GT(agree[d], 0.5) << "dimension " << d;
  // the labelled motion (1 cm per unit action) ends where the tracked hand ends, on every axis,
  // within the mocap's last lead (here under 1 cm): the labelled mocap follows the track and
  // its errors never add up (the "action" target's labels end 1.2, 0.7 and 2.3 cm off here)
  for (int a = 0; a < 3; ++a) {
    double sum_cm = 0;
    for (const Action& act : labels->actions) sum_cm += act[a];
    const double moved_cm = (labels->states.back()[a] - labels->states.front()[a]) * 100;
    std::printf("[ measured ] axis %d: labelled motion %.2f cm, tracked hand %.2f cm\n", a, sum_cm, moved_cm);
    EXPECT_NEAR(sum_cm, moved_cm, 1.0) << "axis " << a;
  }
  for (const Action& act : labels->actions) {
    for (double v : act) {
      EXPECT_GE(v, -1.0);
      EXPECT_LE(v, 1.0);
    }
  }

  // the checkpoint records the target: a loaded labeler labels alike
  const fs::path dir = fs::temp_directory_path() / ("labeler-pose-mocap-" + std::to_string(::getpid()));
  ASSERT_TRUE(labeler->Save(dir.string()).ok());
  auto loaded = MakeLabeler("labeler-pose", "response_target = \"action\"\n");  // the checkpoint's target wins
  ASSERT_TRUE(loaded.ok());
  ASSERT_TRUE((*loaded)->Load(dir.string()).ok());
  auto again = (*loaded)->Label(VideoOf(held_out), "");
  ASSERT_TRUE(again.ok());
  for (size_t t = 0; t < again->actions.size(); ++t) {
    for (int d = 0; d < 4; ++d) EXPECT_NEAR(again->actions[t][d], labels->actions[t][d], 1e-5);
  }
  fs::remove_all(dir);

  auto wrong = MakeLabeler("labeler-pose", "response_target = \"velocity\"\n");
  ASSERT_FALSE(wrong.ok());
  EXPECT_THAT(wrong.status().message(), HasSubstr("response_target"));
}

TEST(LabelerPoseTest, FindsTheHandAndRecoversTheActions) {
  // the response model predicting the actions themselves (the default predicts the mocap's lead)
  Trained t;
  ASSERT_NO_FATAL_FAILURE(TrainAndLabel("response_target = \"action\"\n", &t));
  const auto& labeler = t.labeler;
  const auto& labels = t.labels;
  const Episode& held_out = t.held_out;
  EpisodeList& train = t.train;
  EpisodeList& validation = t.validation;
  Monitor monitor;
  // the labelled hand is near the true one, the labelled directions well above chance (1/3)
  double error = 0;
  for (size_t t = 0; t < labels->states.size(); ++t) {
    for (int a = 0; a < 3; ++a) error += std::pow(labels->states[t][a] - held_out.states[t][a], 2);
  }
  const double rms_cm = std::sqrt(error / static_cast<double>(labels->states.size())) * 100;
  std::printf("[ measured ] hand error %.2f cm rms\n", rms_cm);
  EXPECT_LT(rms_cm, 8.0);
  const std::vector<double> agree = Agreement(*labels, held_out);
  std::printf("[ measured ] agreement x %.2f y %.2f z %.2f grip %.2f\n", agree[0], agree[1], agree[2], agree[3]);
  for (int d = 0; d < 3; ++d) EXPECT_GT(agree[d], 0.5) << "dimension " << d;

  // the checkpoint labels alike
  const fs::path dir = fs::temp_directory_path() / ("labeler-pose-test-" + std::to_string(::getpid()));
  ASSERT_TRUE(labeler->Save(dir.string()).ok());
  auto loaded = MakeLabeler("labeler-pose");
  ASSERT_TRUE(loaded.ok());
  Status load = (*loaded)->Load(dir.string());
  ASSERT_TRUE(load.ok()) << load.ToString();
  auto again = (*loaded)->Label(VideoOf(held_out), "");
  ASSERT_TRUE(again.ok());
  for (size_t t = 0; t < again->actions.size(); ++t) {
    for (int d = 0; d < 4; ++d) EXPECT_NEAR(again->actions[t][d], labels->actions[t][d], 1e-5);
  }
  // the oracle refuses a checkpoint of the learned labeler, naming both
  auto oracle = MakeLabeler("labeler-pose-oracle");
  ASSERT_TRUE(oracle.ok());
  Status wrong = (*oracle)->Load(dir.string());
  EXPECT_THAT(wrong.message(), HasSubstr("holds a checkpoint of labeler-pose"));

  // detector_from: a labeler that reuses this detector and fits only its own response model
  // places the hand exactly where this one does
  auto reuse = MakeLabeler("labeler-pose", "detector_from = \"" + dir.string() + "\"\nmirror_xy = false\n");
  ASSERT_TRUE(reuse.ok()) << reuse.status().ToString();
  Status retrained = (*reuse)->Train(train, &validation, monitor);
  ASSERT_TRUE(retrained.ok()) << retrained.ToString();
  auto reused = (*reuse)->Label(VideoOf(held_out), "");
  ASSERT_TRUE(reused.ok()) << reused.status().ToString();
  for (size_t t = 0; t < reused->states.size(); ++t) {
    for (int a = 0; a < 4; ++a) EXPECT_NEAR(reused->states[t][a], labels->states[t][a], 1e-6);
  }
  auto missing = MakeLabeler("labeler-pose", "detector_from = \"" + (dir / "absent").string() + "\"\n");
  ASSERT_TRUE(missing.ok());
  Status refused_reuse = (*missing)->Train(train, nullptr, monitor);
  EXPECT_FALSE(refused_reuse.ok());
  EXPECT_THAT(refused_reuse.message(), HasSubstr("absent"));
  fs::remove_all(dir);

  // a video it cannot place in the world: no camera, or another camera or size
  Video no_camera = VideoOf(held_out);
  no_camera.camera.reset();
  auto refused = labeler->Label(no_camera, "");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(refused.status().message(), HasSubstr("does not say which camera rendered it"));
  Video moved = VideoOf(held_out);
  moved.camera->distance = 1.5;
  refused = labeler->Label(moved, "");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("is not the camera the detector was trained on"));
}

TEST(LabelerPoseTest, TrainingDataWithoutACameraIsRefused) {
  auto labeler = MakeLabeler("labeler-pose");
  ASSERT_TRUE(labeler.ok());
  EpisodeList train({Synthetic(1, /*with_camera=*/false)});
  Monitor monitor;
  Status s = (*labeler)->Train(train, nullptr, monitor);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(s.message(), HasSubstr("does not say which camera rendered its frames"));
}

TEST(LabelerPoseOracleTest, LabelsTheRecordedTrajectoryAndRefusesWithoutIt) {
  auto oracle = MakeLabeler("labeler-pose-oracle");
  ASSERT_TRUE(oracle.ok()) << oracle.status().ToString();
  EXPECT_NE(Info("labeler-pose-oracle").flags & DEMOGEN_PLUGIN_FLAG_ORACLE, 0u);
  EXPECT_EQ(Info("labeler-pose").flags & DEMOGEN_PLUGIN_FLAG_ORACLE, 0u);
  EpisodeList train = Episodes(1, 10);
  Monitor monitor;
  ASSERT_TRUE((*oracle)->Train(train, nullptr, monitor).ok());

  const Episode held_out = Synthetic(500);
  nlohmann::json hand = nlohmann::json::array();
  for (const auto& s : held_out.states) hand.push_back({s[0], s[1], s[2], s[3]});
  auto labels = (*oracle)->Label(VideoOf(held_out), nlohmann::json{{"oracle_hand", hand}}.dump());
  ASSERT_TRUE(labels.ok()) << labels.status().ToString();
  const std::vector<double> agree = Agreement(*labels, held_out);
  std::printf("[ measured ] pose oracle agreement x %.2f y %.2f z %.2f grip %.2f\n", agree[0], agree[1], agree[2], agree[3]);
  for (int d = 0; d < 4; ++d) EXPECT_GT(agree[d], 0.6) << "dimension " << d;

  // trained mirrored (the default), the model is exactly symmetric: a hand that does not move
  // gets no x or y direction, whatever the training tasks pushed in
  nlohmann::json still = nlohmann::json::array();
  for (size_t t = 0; t < held_out.states.size(); ++t) still.push_back({0.05, 0.6, 0.2, 0.3});
  auto resting = (*oracle)->Label(VideoOf(held_out), nlohmann::json{{"oracle_hand", still}}.dump());
  ASSERT_TRUE(resting.ok()) << resting.status().ToString();
  for (const Action& a : resting->actions) {
    EXPECT_NEAR(a[0], 0.0, 1e-6);
    EXPECT_NEAR(a[1], 0.0, 1e-6);
  }

  auto refused = (*oracle)->Label(VideoOf(held_out), "{}");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(refused.status().message(), HasSubstr("record_oracle_actions = true"));
  hand.erase(hand.begin());
  refused = (*oracle)->Label(VideoOf(held_out), nlohmann::json{{"oracle_hand", hand}}.dump());
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("oracle_hand rows for"));
}

TEST(LabelerPoseOracleTest, ResponsePlayFalseLearnsTheResponseFromDemonstrationsOnly) {
  // robot play: episodes whose actions are random jerks, not the purposeful motion of a demo
  EpisodeList experts = Episodes(1, 6);
  EpisodeList mixed = Episodes(1, 6), plays;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jerk(-1.0, 1.0);
  for (uint64_t seed = 200; seed < 204; ++seed) {
    Episode play = Synthetic(seed);
    play.provenance = "play";
    for (Action& a : play.actions) a = {jerk(rng), jerk(rng), jerk(rng), jerk(rng)};
    mixed.push_back(play);
    plays.push_back(play);
  }
  const Episode held_out = Synthetic(500);
  nlohmann::json hand = nlohmann::json::array();
  for (const auto& s : held_out.states) hand.push_back({s[0], s[1], s[2], s[3]});
  const std::string meta = nlohmann::json{{"oracle_hand", hand}}.dump();
  auto labels_of = [&](const std::string& config, const EpisodeList& train) -> Expected<Labels> {
    auto oracle = MakeLabeler("labeler-pose-oracle", config);
    if (!oracle.ok()) return oracle.status();
    Monitor monitor;
    DEMOGEN_RETURN_IF_ERROR((*oracle)->Train(train, nullptr, monitor));
    return (*oracle)->Label(VideoOf(held_out), meta);
  };
  auto alone = labels_of("", experts);
  auto without_play = labels_of("response_play = false\n", mixed);
  auto with_play = labels_of("", mixed);
  ASSERT_TRUE(alone.ok()) << alone.status().ToString();
  ASSERT_TRUE(without_play.ok()) << without_play.status().ToString();
  ASSERT_TRUE(with_play.ok()) << with_play.status().ToString();
  // play left out: the very model the demonstrations alone give; play in: another one
  double moved = 0;
  for (size_t t = 0; t < alone->actions.size(); ++t) {
    for (int d = 0; d < 4; ++d) {
      EXPECT_NEAR(without_play->actions[t][d], alone->actions[t][d], 1e-6) << t << " " << d;
      moved = std::max(moved, std::abs(with_play->actions[t][d] - alone->actions[t][d]));
    }
  }
  EXPECT_GT(moved, 1e-3) << "the play episodes should change a model trained on them";

  // play alone leaves the response model nothing: refused, saying how to fix it
  auto refused = labels_of("response_play = false\n", plays);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), HasSubstr("set response_play = true"));
}

}  // namespace
}  // namespace demogen::labeler_pose
