// The experts job, and the task selection other jobs share (not installed).
#pragma once

#include <string>
#include <vector>

#include "demogen/core/job.h"
#include "demogen/core/tasks/task_suite.h"

namespace demogen::core {

/// Task names or set names -> task definitions, in order, without repeats.
Expected<std::vector<const tasks::TaskDefinition*>> SelectTasks(const tasks::TaskSuite& suite,
                                                                const std::vector<std::string>& names);
/// The task suite a job section's `tasks_dir` names (empty: the shipped configs/tasks).
Expected<tasks::TaskSuite> LoadSuite(const Config& section);

/// The schema entries every task-set job's section has: `tasks` and `tasks_dir`.
std::string TaskSetSchema();

/// The flags every task-set job's verb has: --simulator, --tasks, --episodes, --epsilon,
/// setting keys of the job's `section`.
std::vector<JobFlag> TaskSetFlags(const std::string& section, const std::string& episodes_help);

Job ExpertsJob();
std::string ExpertsSchema();

}  // namespace demogen::core
