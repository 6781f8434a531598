// Tiny synthetic episodes for the learner suites (not installed).
//
// Two reach-like episodes of kSteps steps with the shapes of the host's datasets: 39-D states
// (the MetaWorld layout: hand at [0, 3), goal at [36, 39)), 4-D actions in [-1, 1] that move
// the hand toward the goal, and a 128x128 RGB frame per state (the collect job's default
// size) whose pixels depend on the hand position, under the camera name "agentview", with the
// default Camera as the video's camera (a collected dataset records the one it used).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstdint>
#include <string>
#include <vector>

#include "demogen/learning.h"
#include "demogen/types.h"

namespace demogen::testkit::internal {

inline constexpr int kSteps = 12;
inline constexpr int kFrameSize = 128;
inline constexpr const char* kCamera = "agentview";

inline Image SyntheticFrame(const std::vector<double>& state) {
  Image image;
  image.width = image.height = kFrameSize;
  image.channels = 3;
  image.pixels.resize(static_cast<size_t>(kFrameSize) * kFrameSize * 3);
  // a bright square where the hand is, over a gradient
  const int cx = static_cast<int>((state[0] + 0.5) * kFrameSize);
  const int cy = static_cast<int>((state[1] - 0.3) * kFrameSize);
  for (int y = 0; y < kFrameSize; ++y) {
    for (int x = 0; x < kFrameSize; ++x) {
      const bool hand = std::abs(x - cx) < 6 && std::abs(y - cy) < 6;
      uint8_t* p = &image.pixels[(static_cast<size_t>(y) * kFrameSize + x) * 3];
      p[0] = hand ? 250 : static_cast<uint8_t>(x);
      p[1] = hand ? 250 : static_cast<uint8_t>(y);
      p[2] = hand ? 20 : static_cast<uint8_t>(100 + static_cast<int>(state[2] * 100) % 100);
    }
  }
  return image;
}

inline Episode SyntheticEpisode(int index) {
  Episode e;
  e.task = {index % 2 == 0 ? "reach" : "reach-wall", "reach", index % 2 == 0 ? "reach the goal" : "reach the goal over the wall"};
  e.seed = static_cast<uint64_t>(index);
  e.provenance = "expert";
  std::vector<double> hand = {0.0 + 0.05 * index, 0.6, 0.2};
  const std::vector<double> goal = {0.1 - 0.1 * index, 0.8, 0.25};
  e.video.fps = 80;
  e.video.camera = Camera{};
  for (int t = 0; t < kSteps; ++t) {
    std::vector<double> state(39, 0.0);
    for (int i = 0; i < 3; ++i) {
      state[i] = hand[i];
      state[18 + i] = hand[i];
      state[36 + i] = goal[i];
    }
    state[3] = 1.0;
    Action a(4);
    for (int i = 0; i < 3; ++i) a[i] = std::clamp(10.0 * (goal[i] - hand[i]), -1.0, 1.0);
    a[3] = -1.0;
    e.states.push_back(state);
    e.actions.push_back(a);
    e.rewards.push_back(-std::abs(goal[0] - hand[0]));
    e.successes.push_back(0);
    e.video.frames.push_back(SyntheticFrame(state));
    for (int i = 0; i < 3; ++i) hand[i] += 0.01 * a[i];
  }
  return e;
}

/// Two episodes of two tasks of the reach group.
inline EpisodeList SyntheticEpisodes() { return EpisodeList({SyntheticEpisode(0), SyntheticEpisode(1)}); }

/// A monitor that counts reports and, optionally, asks to stop after `stop_after` reports.
class CountingMonitor final : public TrainingMonitor {
 public:
  explicit CountingMonitor(int64_t stop_after = -1) : stop_after_(stop_after) {}
  void Report(int64_t done, int64_t total, const Metrics& metrics) override {
    ++reports_;
    last_done_ = done;
    last_total_ = total;
    metrics_ = metrics;
    if (stopping_) ++reports_after_stop_;
  }
  bool StopRequested() const override {
    ++asked_;
    const bool stop = stop_after_ >= 0 && reports_ >= stop_after_;
    if (stop && !stopping_) {
      stopping_ = true;
      stop_answered_at_ = asked_;
      stop_time_ = std::chrono::steady_clock::now();
    }
    return stop;
  }
  int64_t reports() const { return reports_; }
  int64_t asked() const { return asked_; }
  int64_t asked_after_stop() const { return stopping_ ? asked_ - stop_answered_at_ : 0; }
  int64_t reports_after_stop() const { return reports_after_stop_; }
  bool stopped() const { return stopping_; }
  /// Seconds since StopRequested() first answered true.
  double seconds_since_stop() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - stop_time_).count();
  }
  int64_t last_done() const { return last_done_; }
  int64_t last_total() const { return last_total_; }
  const Metrics& metrics() const { return metrics_; }

 private:
  int64_t stop_after_;
  int64_t reports_ = 0;
  int64_t last_done_ = 0;
  int64_t last_total_ = 0;
  int64_t reports_after_stop_ = 0;
  Metrics metrics_;
  mutable int64_t asked_ = 0;
  mutable bool stopping_ = false;
  mutable int64_t stop_answered_at_ = 0;
  mutable std::chrono::steady_clock::time_point stop_time_;
};

}  // namespace demogen::testkit::internal
