// The few-shot boundary: vocabulary for all tasks, plans and scenes for few-shot tasks only.
#include "demogen/core/tasks/knowledge.h"

#include <algorithm>
#include <set>

#include "demogen/core/tasks/plan_derivation.h"
#include "demogen/core/tasks/task_env.h"
#include "demogen/kinematics.h"

namespace demogen::core::tasks {

Expected<PlanningKnowledge> BuildPlanningKnowledge(const TaskSuite& suite, const std::vector<std::string>& fewshot,
                                                   uint64_t example_seed, Simulator* derive_on) {
  PlanningKnowledge k;
  for (const std::string& name : suite.TaskNames()) {
    DEMOGEN_ASSIGN_OR_RETURN(const TaskDefinition* t, suite.Find(name));
    k.tasks.push_back({t->info.name, t->info.group, t->info.instruction});
  }
  std::set<std::string> seen;
  for (const std::string& set : fewshot) {
    DEMOGEN_ASSIGN_OR_RETURN(std::vector<std::string> names, suite.ResolveSet(set));
    for (const std::string& name : names) {
      if (!seen.insert(name).second) continue;
      DEMOGEN_ASSIGN_OR_RETURN(const TaskDefinition* t, suite.Find(name));
      if (derive_on == nullptr && t->plan.steps.empty()) {
        return InvalidArgumentError("few-shot task '" + name + "' (" + t->source_file +
                                    ") has no [plan]; add [[plan.steps]] so a planner can learn from it");
      }
      DEMOGEN_ASSIGN_OR_RETURN(Layout layout, t->SampleLayout(example_seed));
      PlanExample e;
      e.task = {t->info.name, t->info.group, t->info.instruction};
      e.scene = ApplyLayout(t->BuildScene(), layout);
      if (derive_on != nullptr) {
        auto env = TaskEnv::Create(*derive_on, *t);
        if (!env.ok()) return env.status().WithPrefix("deriving the few-shot plan of '" + name + "'");
        auto plan = DeriveExamplePlan(*env, example_seed);
        if (!plan.ok()) return plan.status();
        e.plan = std::move(*plan);
      } else {
        e.plan = t->plan;
      }
      k.examples.push_back(std::move(e));
    }
  }
  return k;
}

namespace {
Expected<std::string> FoldOf(const TaskSuite& suite, const std::string& task, bool own) {
  DEMOGEN_RETURN_IF_ERROR(suite.Find(task).status());
  for (const char* fold : {"fold1", "fold2"}) {
    auto names = suite.ResolveSet(fold);
    if (!names.ok()) return names.status();
    if (std::find(names->begin(), names->end(), task) != names->end()) {
      if (own) return std::string(fold);
      return std::string(std::string(fold) == "fold1" ? "fold2" : "fold1");
    }
  }
  return NotFoundError("task '" + task + "' is in neither fold1 nor fold2 of " + suite.directory() +
                       "/sets.toml; name the few-shot tasks explicitly");
}
}  // namespace

Expected<std::string> OtherFold(const TaskSuite& suite, const std::string& task) { return FoldOf(suite, task, false); }
Expected<std::string> OwnFold(const TaskSuite& suite, const std::string& task) { return FoldOf(suite, task, true); }

}  // namespace demogen::core::tasks
