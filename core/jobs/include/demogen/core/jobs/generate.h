// demogen/core/jobs/generate.h: from a task sentence to a prompt, a plan and (the generate
// job) demonstration videos, across the few-shot boundary.
//
// The protocol, the same for `demogen expand`, `demogen plan` and `demogen generate`:
//   1. the expander learns the suite's vocabulary only (every task's name, group and
//      instruction; no plan, expert or success predicate) and expands the sentence;
//   2. the task it matched (ExpandedPrompt::task) must be a task of the suite;
//   3. the expander learns the few-shot examples of `generate.examples`: "other-fold" (the
//      default: the fold without the matched task, so it is planned zero-shot), "own-fold"
//      (its own fold: few-shot), or task and set names; then it plans each seeded scene.
// Only core/tasks/knowledge.h builds what the expander is shown.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "demogen/core/plugin_registry.h"
#include "demogen/core/run_config.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core {

/// The examples a planner learned from.
struct FewShotChoice {
  std::vector<std::string> sets;           // as resolved: ["fold2"], or the config's names
  std::vector<std::string> example_tasks;  // the tasks whose plans the expander was shown
  uint64_t example_seed = 0;               // the layout their scenes were shown at
  bool target_among_examples = false;      // true: few-shot; false: the task is planned zero-shot
  bool derived = true;                     // plans cut from the few-shot experts (false: the task files' [plan])
};

/// The expander's reading of a sentence (`demogen expand`).
struct Expansion {
  ExpandedPrompt prompt;  // prompt.task is a task of the suite
  std::string expander;   // plugin name
  std::string expander_version;
};

/// A plan for one seeded scene of the matched task (`demogen plan`).
struct PlanPreview {
  Expansion expansion;
  FewShotChoice fewshot;
  uint64_t seed = 0;  // the episode seed whose layout the plan was made for
  MotionPlan plan;
};

/// Steps 1-2 with the expander of `config` (a resolved config of the generate job; its
/// `generate` table gives tasks_dir). InvalidArgument for an empty sentence, a sentence the
/// expander cannot read (its message names close tasks) or one that matches no known task.
Expected<Expansion> ExpandSentence(const RunConfig& config, PluginRegistry& registry, const std::string& sentence);

/// Steps 1-3 for the scene of episode `seed` (demo i of `generate` uses seed
/// generate.first_seed + i + engine.seed).
Expected<PlanPreview> PlanSentence(const RunConfig& config, PluginRegistry& registry, const std::string& sentence,
                                   uint64_t seed);

/// JSON objects (text) of the value types, in the field names of demogen/types.h.
std::string ExpandedPromptJson(const ExpandedPrompt& prompt);
std::string MotionPlanJson(const MotionPlan& plan);

/// What the verbs print: a few aligned lines for people, or one JSON object.
std::string ExpansionText(const Expansion& expansion);
std::string ExpansionJson(const Expansion& expansion);
std::string PlanPreviewText(const PlanPreview& preview);
std::string PlanPreviewJson(const PlanPreview& preview);

}  // namespace demogen::core
