// demogen/policy_learner.h: the PolicyLearner kind, language-conditioned behaviour cloning.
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

/// Learns a policy (observation, instruction) -> action from demonstrations.
class DEMOGEN_API PolicyLearner {
 public:
  static constexpr std::string_view kKind = "policy_learner";
  static constexpr uint32_t kApiVersion = 3;  // 3: Video carries its camera

  PolicyLearner(const PolicyLearner&) = delete;
  PolicyLearner& operator=(const PolicyLearner&) = delete;
  virtual ~PolicyLearner();

  /// Trains on `demos`. `validation` (few-shot tasks only, never a task evaluated zero-shot;
  /// may be null) may drive model selection and early stopping. Progress and loss curves go
  /// to `monitor`; returns OK when `monitor` asks to stop, keeping the best state so far.
  virtual Status Train(const EpisodeSource& demos, const EpisodeSource* validation, TrainingMonitor& monitor) = 0;

  /// Starts a new episode (clears any frame history).
  virtual Status BeginEpisode(const std::string& instruction) = 0;

  /// The action for the current observation.
  virtual Expected<Action> Act(const Observation& observation) = 0;

  /// Writes and reads a checkpoint. Load refuses a checkpoint of another architecture.
  virtual Status Save(const std::string& path) const = 0;
  virtual Status Load(const std::string& path) = 0;

 protected:
  PolicyLearner() = default;
};

}  // namespace v1
}  // namespace demogen
