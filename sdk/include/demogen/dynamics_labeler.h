// demogen/dynamics_labeler.h: the DynamicsLabeler kind, the paper's inverse dynamics model.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "demogen/export.h"
#include "demogen/learning.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen {
inline namespace v1 {

/// Labels a video: the state at each frame and the action between consecutive frames.
struct Labels {
  std::vector<std::vector<double>> states;  // one per frame
  std::vector<Action> actions;              // one per frame transition
};

/// Learns to recover actions from videos and applies it to videos without actions.
class DEMOGEN_API DynamicsLabeler {
 public:
  static constexpr std::string_view kKind = "dynamics_labeler";
  static constexpr uint32_t kApiVersion = 3;  // 3: Video carries its camera

  DynamicsLabeler(const DynamicsLabeler&) = delete;
  DynamicsLabeler& operator=(const DynamicsLabeler&) = delete;
  virtual ~DynamicsLabeler();

  /// Trains on episodes that carry video, states and actions (the few-shot tasks' expert
  /// episodes); `validation` (few-shot only; may be null) may drive early stopping. Progress
  /// goes to `monitor`; returns OK when it asks to stop, keeping the best state so far.
  virtual Status Train(const EpisodeSource& episodes, const EpisodeSource* validation, TrainingMonitor& monitor) = 0;

  /// Labels one video. `metadata_json` is the generator's metadata for it ("" when none):
  /// an oracle labeler reads recorded actions from it, a learned one ignores it.
  /// InvalidArgument for an empty video or frames of the wrong size.
  virtual Expected<Labels> Label(const Video& video, const std::string& metadata_json) = 0;

  /// Writes and reads a checkpoint. Load refuses a checkpoint of another architecture.
  virtual Status Save(const std::string& path) const = 0;
  virtual Status Load(const std::string& path) = 0;

 protected:
  DynamicsLabeler() = default;
};

}  // namespace v1
}  // namespace demogen
