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
///
/// Contract (what the host relies on; the conformance kit checks what it can):
/// - Lifetime: created from its config, then either Train or Load, then episodes of
///   BeginEpisode followed by Act calls (one per control step, up to the task's horizon), and
///   at most one Save. One object is called from one thread at a time.
/// - Errors are returned, never thrown (an escaping exception is reported as INTERNAL naming
///   the plugin and the method). INVALID_ARGUMENT for input wrong in itself (the CLI exits 2),
///   FAILED_PRECONDITION for a call the state does not allow (Act before BeginEpisode, before
///   Train/Load) or an observation lacking what the policy needs (no image for an image
///   policy: eval with `eval.images = true`), NOT_FOUND / DATA_LOSS for a checkpoint that is
///   absent / unreadable; anything else exits 1. Messages name what was wrong and the fix.
/// - Generalisation: BeginEpisode receives instructions never seen in training (the zero-shot
///   tasks); the policy must act on them, never refuse them. Training data are expert demos of
///   few-shot tasks and, for the paper's experiment, labelled generated demos of any task; the
///   host never hands a zero-shot task's expert demos to Train or to `validation`.
/// - A policy that reads `Observation::state` rather than frames declares
///   DEMOGEN_PLUGIN_FLAG_STATE_POLICY: the experiment then trains it on generated demos only
///   with a labeler that declares DEMOGEN_PLUGIN_FLAG_LABELS_STATE, and refuses otherwise
///   before its first stage.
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

  /// Starts a new episode (clears any frame history). The instruction is the task's sentence.
  virtual Status BeginEpisode(const std::string& instruction) = 0;

  /// The action for the current observation: 4-D, [dx, dy, dz, grip], each in [-1, 1] (the
  /// environment clips). An action of another size or with a non-finite value stops the
  /// evaluation with INVALID_ARGUMENT naming the plugin, the step and the seed.
  virtual Expected<Action> Act(const Observation& observation) = 0;

  /// Writes and reads a checkpoint. `path` is the run directory's `checkpoint` entry, which does
  /// not exist yet: Save creates it, as one file or as a folder (the plugin's choice), and Load
  /// reads what Save wrote. Load refuses a checkpoint of another plugin, architecture or
  /// version, naming both, and a path that does not exist, naming it.
  virtual Status Save(const std::string& path) const = 0;
  virtual Status Load(const std::string& path) = 0;

 protected:
  PolicyLearner() = default;
};

}  // namespace v1
}  // namespace demogen
