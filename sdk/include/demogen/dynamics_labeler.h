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
///
/// Contract (what the host relies on; the conformance kit checks what it can):
/// - Lifetime: created from its config, then either Train or Load, then any number of Label
///   calls and at most one Save. The host calls one object from one thread at a time; it never
///   calls Label concurrently on the same object.
/// - Errors are returned, never thrown: the host also catches an escaping exception and reports
///   it as INTERNAL naming the plugin and the method, but that is a bug. Return
///   INVALID_ARGUMENT for input that is wrong in itself (the CLI exits 2: bad usage),
///   FAILED_PRECONDITION for a call the object's state does not allow or data lacking what the
///   model needs (a video without the camera it was trained on, Label before Train/Load),
///   NOT_FOUND / DATA_LOSS for a checkpoint that is absent / unreadable; anything else exits 1.
///   Every message names what was wrong and, where there is one, the fix.
/// - Generalisation: Label is called on videos of tasks never trained on (that is the
///   product); it must label them like any other video and never refuse a task for being new.
///   A learned labeler reads nothing but the frames and their camera; reading recorded actions
///   or states from `metadata_json` makes it an oracle, which must say so in its plugin flags
///   (DEMOGEN_PLUGIN_FLAG_ORACLE): the label job then requires `--oracle` for it.
/// - States: a labeler whose states are, for every frame, the whole observation vector the
///   simulator reports (what a DEMOGEN_PLUGIN_FLAG_STATE_POLICY policy trains on) declares
///   DEMOGEN_PLUGIN_FLAG_LABELS_STATE; one that labels less (the hand only) or none does not.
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
  /// `episodes` may be read several times (each pass re-reads the files; hold what you need).
  /// FAILED_PRECONDITION when the episodes lack what the model needs (video, actions, a
  /// camera), naming the episode; INVALID_ARGUMENT for an empty source.
  virtual Status Train(const EpisodeSource& episodes, const EpisodeSource* validation, TrainingMonitor& monitor) = 0;

  /// Labels one video. `metadata_json` is the generator's metadata for it ("" when none): an
  /// ORACLE labeler reads recorded actions from it; a learned labeler is given it without the
  /// generator's ground truth (the label job removes every "oracle_*" key).
  /// InvalidArgument for an empty video or frames of the wrong size. Returns one state per
  /// frame (any width, the same for every frame; the label job writes it as obs) and one
  /// 4-D action per transition, [dx, dy, dz, grip] in [-1, 1].
  virtual Expected<Labels> Label(const Video& video, const std::string& metadata_json) = 0;

  /// Writes and reads a checkpoint. `path` is the run directory's `checkpoint` entry, which does
  /// not exist yet: Save creates it, as one file or as a folder (the plugin's choice), and Load
  /// reads what Save wrote. Load refuses a checkpoint of another plugin, architecture or
  /// version, naming both, and a path that does not exist, naming it.
  virtual Status Save(const std::string& path) const = 0;
  virtual Status Load(const std::string& path) = 0;

 protected:
  DynamicsLabeler() = default;
};

}  // namespace v1
}  // namespace demogen
