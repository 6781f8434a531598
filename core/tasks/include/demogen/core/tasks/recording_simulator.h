// demogen/core/tasks/recording_simulator.h: watching a simulator someone else drives, and
// judging from what it showed whether a task's success predicate ever held.
//
// The generate job hands a RecordingSimulator to a video generator; afterwards the host alone
// evaluates the task's predicate on the readouts, for reporting only.
#pragma once

#include <optional>
#include <vector>

#include "demogen/core/tasks/task_definition.h"
#include "demogen/simulator.h"
#include "demogen/status.h"

namespace demogen::core::tasks {

/// Forwards every call to `inner` and keeps the readout after each Reset and Step. Not
/// copyable; `inner` must outlive it.
class RecordingSimulator final : public Simulator {
 public:
  explicit RecordingSimulator(Simulator& inner) : inner_(inner) {}

  Status Build(const Scene& scene) override;
  Status Reset(const Layout& layout) override;
  Status Step(const Control& control) override;
  Expected<Readout> Read() const override { return inner_.Read(); }
  Expected<Image> Render(const Camera& camera) override { return inner_.Render(camera); }
  Expected<SimState> SaveState() const override { return inner_.SaveState(); }
  Status RestoreState(const SimState& state) override { return inner_.RestoreState(state); }

  /// Readouts since the last Reset: [0] after the reset, [k] after the k-th step.
  const std::vector<Readout>& readouts() const { return readouts_; }

 private:
  Status Record();

  Simulator& inner_;
  std::vector<Readout> readouts_;
};

/// Whether the task's success predicate held at a readout, and first where.
struct Judgement {
  bool accomplished = false;
  std::optional<int> first_success_step;  // control steps taken when the predicate first held
};

/// The success predicate of `task` at each readout of an episode laid out by `setup`.
Expected<Judgement> Judge(const TaskDefinition& task, const EpisodeSetup& setup, const std::vector<Readout>& readouts);

}  // namespace demogen::core::tasks
