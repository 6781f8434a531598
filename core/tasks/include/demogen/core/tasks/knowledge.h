// demogen/core/tasks/knowledge.h: what a planner may learn from the suite, and what it may not.
//
// This is the one place where task data crosses into a PromptExpander. It copies each task's
// name, group and instruction (the vocabulary), and for the few-shot tasks only their
// demonstration plan ([plan]) and scene. It never copies any task's expert, success predicate
// or goal rule: those stay with the evaluator.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/core/tasks/task_suite.h"
#include "demogen/prompt_expander.h"
#include "demogen/simulator.h"
#include "demogen/status.h"

namespace demogen::core::tasks {

/// Vocabulary of every task, examples of `fewshot` (task or set names) with their scenes at
/// the layout of `example_seed`. With `derive_on`, each example's plan is derived from the
/// task's own scripted expert run on that simulator at that layout (DeriveExamplePlan,
/// plan_derivation.h); without, it is the plan written in the task file ([plan], an ablation:
/// those plans were written with the other fold's tasks in view), and InvalidArgument when a
/// few-shot task has none.
Expected<PlanningKnowledge> BuildPlanningKnowledge(const TaskSuite& suite, const std::vector<std::string>& fewshot,
                                                   uint64_t example_seed = 0, Simulator* derive_on = nullptr);

/// The few-shot set for planning `task` zero-shot: the fold of sets.toml ("fold1", "fold2")
/// that does not hold it. NotFound when no fold holds the task.
Expected<std::string> OtherFold(const TaskSuite& suite, const std::string& task);

/// The fold that holds `task`. NotFound when none does.
Expected<std::string> OwnFold(const TaskSuite& suite, const std::string& task);

}  // namespace demogen::core::tasks
