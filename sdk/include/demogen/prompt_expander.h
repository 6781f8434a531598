// demogen/prompt_expander.h: the PromptExpander kind, the paper's vision-language model.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "demogen/export.h"
#include "demogen/scene.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen {
inline namespace v1 {

/// Expands a task sentence into emphasised keywords and plans the gripper's motion.
class DEMOGEN_API PromptExpander {
 public:
  static constexpr std::string_view kKind = "prompt_expander";
  static constexpr uint32_t kApiVersion = 1;

  PromptExpander(const PromptExpander&) = delete;
  PromptExpander& operator=(const PromptExpander&) = delete;
  virtual ~PromptExpander();

  /// Extracts key objects, actions and context of `instruction`. InvalidArgument when the
  /// sentence names nothing the expander knows.
  virtual Expected<ExpandedPrompt> Expand(const std::string& instruction) = 0;

  /// Plans a motion for `prompt` in `scene` (what a VLM would see of it). InvalidArgument
  /// with a reason when no valid plan exists.
  virtual Expected<MotionPlan> Plan(const ExpandedPrompt& prompt, const Scene& scene) = 0;

 protected:
  PromptExpander() = default;
};

}  // namespace v1
}  // namespace demogen
