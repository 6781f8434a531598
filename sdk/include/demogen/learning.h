// demogen/learning.h: what a learner (DynamicsLabeler, PolicyLearner) trains from and reports to.
//
// Datasets reach a learner as an EpisodeSource it reads one episode at a time, as many passes
// as it likes, so a dataset far larger than memory can be trained on (the host's source reads
// HDF5 demo by demo). A learner reports progress and scalars to a TrainingMonitor, which draws
// the progress bar, writes the run's metrics and can ask it to stop.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "demogen/export.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen {
inline namespace v1 {

/// One episode's identity and shape, known without reading its arrays.
struct EpisodeInfo {
  TaskInfo task;
  uint64_t seed = 0;
  std::string provenance;  // "expert", "generated+labeler-idm", ...
  size_t length = 0;       // actions (frames = length + 1 when the episode has a video)
  bool has_actions = false;
  bool has_video = false;
  int width = 0, height = 0;  // of the video frames, when it has one
  /// false when the dataset was labelled without states (an oracle labelling for image
  /// policies): Read then returns an empty Episode::states, and a learner that needs states
  /// refuses the episode.
  bool has_states = true;
};

/// Episodes read one at a time. Not thread-safe; the host's implementations validate each
/// episode as it is read (missing keys, NaN actions, mismatched lengths are InvalidArgument
/// naming the file, the demo and the key).
class DEMOGEN_API EpisodeSource {
 public:
  virtual ~EpisodeSource();
  virtual size_t size() const = 0;
  virtual Expected<EpisodeInfo> Info(size_t index) const = 0;
  /// The episode's arrays; its video frames only when `with_video` (they are the heavy part),
  /// and the video's camera (metadata) either way.
  virtual Expected<Episode> Read(size_t index, bool with_video) const = 0;
};

/// Episodes held in memory: for small datasets, tests and tools. Copyable.
class EpisodeList final : public EpisodeSource {
 public:
  EpisodeList() = default;
  explicit EpisodeList(std::vector<Episode> episodes) : episodes_(std::move(episodes)) {}
  size_t size() const override { return episodes_.size(); }
  Expected<EpisodeInfo> Info(size_t index) const override {
    if (index >= episodes_.size()) return OutOfRangeError("episode " + std::to_string(index) + " of " + std::to_string(episodes_.size()));
    const Episode& e = episodes_[index];
    EpisodeInfo info;
    info.task = e.task;
    info.seed = e.seed;
    info.provenance = e.provenance;
    info.length = e.actions.empty() ? (e.video.frames.empty() ? e.states.size() : e.video.frames.size() - 1) : e.actions.size();
    info.has_actions = !e.actions.empty();
    info.has_video = !e.video.frames.empty();
    info.has_states = !e.states.empty() || e.actions.empty();
    if (info.has_video) {
      info.width = e.video.frames[0].width;
      info.height = e.video.frames[0].height;
    }
    return info;
  }
  Expected<Episode> Read(size_t index, bool with_video) const override {
    if (index >= episodes_.size()) return OutOfRangeError("episode " + std::to_string(index) + " of " + std::to_string(episodes_.size()));
    Episode e = episodes_[index];
    if (!with_video) e.video.frames.clear();  // its camera is metadata: kept
    return e;
  }
  void push_back(Episode e) { episodes_.push_back(std::move(e)); }
  const std::vector<Episode>& episodes() const { return episodes_; }

 private:
  std::vector<Episode> episodes_;
};

/// Named scalars of one report: {"loss", 0.12}, {"val_loss", 0.2}, {"samples_per_s", 900}.
using Metrics = std::vector<std::pair<std::string, double>>;

/// Where a learner reports while it trains. Implemented by the host.
class DEMOGEN_API TrainingMonitor {
 public:
  virtual ~TrainingMonitor();
  /// Progress: `done` of `total` units (optimiser steps or epochs as the learner counts them;
  /// total 0 = unknown) and the scalars to log at this point.
  virtual void Report(int64_t done, int64_t total, const Metrics& metrics) = 0;
  /// True when training should end now (an interrupt, a time limit); the learner keeps its
  /// best state so far and returns OK.
  virtual bool StopRequested() const = 0;
};

}  // namespace v1
}  // namespace demogen
