// RecordingSimulator and Judge: the host's view of an episode a generator drove.
#include "demogen/core/tasks/recording_simulator.h"

#include "demogen/core/tasks/task_env.h"

namespace demogen::core::tasks {

Status RecordingSimulator::Build(const Scene& scene) {
  readouts_.clear();
  return inner_.Build(scene);
}

Status RecordingSimulator::Reset(const Layout& layout) {
  readouts_.clear();
  DEMOGEN_RETURN_IF_ERROR(inner_.Reset(layout));
  return Record();
}

Status RecordingSimulator::Step(const Control& control) {
  DEMOGEN_RETURN_IF_ERROR(inner_.Step(control));
  return Record();
}

Status RecordingSimulator::Record() {
  DEMOGEN_ASSIGN_OR_RETURN(Readout r, inner_.Read());
  readouts_.push_back(std::move(r));
  return OkStatus();
}

Expected<Judgement> Judge(const TaskDefinition& task, const EpisodeSetup& setup, const std::vector<Readout>& readouts) {
  Judgement j;
  for (size_t k = 0; k < readouts.size(); ++k) {
    DEMOGEN_ASSIGN_OR_RETURN(TaskState state, TaskStateOf(task, readouts[k], setup.goal));
    DEMOGEN_ASSIGN_OR_RETURN(bool success, task.IsSuccess(state));
    if (success) {
      j.accomplished = true;
      j.first_success_step = static_cast<int>(k);
      break;
    }
  }
  return j;
}

}  // namespace demogen::core::tasks
