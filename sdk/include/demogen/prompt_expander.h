// demogen/prompt_expander.h: the PromptExpander kind, the paper's vision-language model.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "demogen/export.h"
#include "demogen/scene.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen {
inline namespace v1 {

/// A task the expander may recognise in a sentence: its name and words only.
struct KnownTask {
  std::string name;         // "door-open"
  std::string group;        // "door"
  std::string instruction;  // "open the door"
};

/// A few-shot example: a task the planner may learn from, with the plan that demonstrates it
/// (the scripted expert written in the plan vocabulary of demogen/plan.h) and the scene it was
/// written for (one episode's layout applied, see ApplyLayout in demogen/kinematics.h).
struct PlanExample {
  KnownTask task;
  Scene scene;
  MotionPlan plan;
};

/// What the host lets an expander know before it expands and plans.
///   - `tasks`: every task of the suite, by name and words (the vocabulary a sentence is
///     matched against; no plan, expert or success predicate).
///   - `examples`: the few-shot tasks only. A task the host evaluates zero-shot is never among
///     them, so a planner cannot copy its demonstration.
struct PlanningKnowledge {
  std::vector<KnownTask> tasks;
  std::vector<PlanExample> examples;
};

/// Expands a task sentence into emphasised keywords and plans the gripper's motion.
///
/// Contract (what the host relies on; the conformance kit checks what it can):
/// - States: created -> Learn (the host always calls it first, and again for another fold)
///   -> any number of Expand and Plan calls. Expand and Plan never depend on an earlier
///   Expand or Plan (each sentence and scene stands alone), only on what Learn gave.
/// - Errors are returned, never thrown (the host catches an escaping exception and reports it
///   as INTERNAL naming the plugin and the method, but that is a bug). INVALID_ARGUMENT for
///   input wrong in itself (the CLI exits 2: bad usage), FAILED_PRECONDITION for a call the
///   object's state does not allow (also exit 2), anything else exits 1 (a failure while
///   running). Every message names what was wrong and, where there is one, the fix.
///   UNAVAILABLE for a service that cannot be reached (an LLM endpoint), naming its URL.
/// - Zero-shot: a sentence of a task that is not among `knowledge.examples` (the product's
///   point) is expanded and planned like any other; it is refused only when no plan can be
///   made, with the reason (what cannot be placed). The expander never reads a zero-shot
///   task's plan, expert or success test: the host does not give them.
/// - ExpandedPrompt::task names a task of `knowledge.tasks` the sentence matches (the host
///   refuses a name that is not one); objects and actions are words of the sentence.
/// - Threading: one object from one thread at a time.
class DEMOGEN_API PromptExpander {
 public:
  static constexpr std::string_view kKind = "prompt_expander";
  static constexpr uint32_t kApiVersion = 2;

  PromptExpander(const PromptExpander&) = delete;
  PromptExpander& operator=(const PromptExpander&) = delete;
  virtual ~PromptExpander();

  /// Takes the host's knowledge; called before Expand and Plan, again whenever it changes (a
  /// new fold). The default keeps nothing, for expanders that know their vocabulary already.
  virtual Status Learn(const PlanningKnowledge& knowledge);

  /// Extracts key objects, actions and context of `instruction`. InvalidArgument when the
  /// sentence names nothing the expander knows.
  virtual Expected<ExpandedPrompt> Expand(const std::string& instruction) = 0;

  /// Plans a motion for `prompt` in `scene` (what a VLM would see of it: the scene of this
  /// episode, its layout applied, with the goal marker where the task puts it). The plan's
  /// steps are in the vocabulary of demogen/plan.h, relative to the scene's entities.
  /// InvalidArgument with a reason when no valid plan exists.
  virtual Expected<MotionPlan> Plan(const ExpandedPrompt& prompt, const Scene& scene) = 0;

 protected:
  PromptExpander() = default;
};

}  // namespace v1
}  // namespace demogen
