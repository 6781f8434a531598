// expander-openai: the few-shot examples and the chat messages built from them.
//
// An example is one JSON object (see DefaultExamples in openai_config.h). For Expand, each
// example becomes a user turn (its instruction) and an assistant turn (its expansion); for
// Plan, each example with a plan becomes a user turn (its expansion and scene) and an
// assistant turn (its plan). The model thus sees replies in exactly the format asked for.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chat_client.h"
#include "demogen/prompt_expander.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::expander_openai {

/// One handwritten example.
struct FewShotExample {
  ExpandedPrompt expansion;          // instruction and its expansion
  nlohmann::json scene;              // the compact scene of the plan (null when not given)
  std::optional<MotionPlan> plan;    // the plan, when the example has one
};

/// Parses examples given as JSON texts (the `examples` key). `source` names them in errors.
Expected<std::vector<FewShotExample>> ParseExamples(const std::vector<std::string>& texts,
                                                    const std::string& source);

/// Reads a JSON file holding an array of example objects (the `examples_file` key).
Expected<std::vector<FewShotExample>> LoadExamplesFile(const std::string& path);

/// The messages of an Expand request: system prompt, the examples, then `instruction`. With
/// known tasks (PromptExpander::Learn) the system prompt lists them and asks for the name of
/// the one the instruction means in a "task" field.
std::vector<ChatMessage> ExpandMessages(const std::vector<FewShotExample>& examples,
                                        const std::vector<KnownTask>& tasks, const std::string& instruction);

/// A few-shot task the host shared (PromptExpander::Learn) as a plan example: its instruction
/// as the expansion, its scene as the plugin describes scenes, its plan.
FewShotExample ExampleOf(const PlanExample& example);

/// The messages of a Plan request: system prompt, the examples that have a plan, then
/// `prompt` in the scene `scene_description` (DescribeScene).
std::vector<ChatMessage> PlanMessages(const std::vector<FewShotExample>& examples,
                                      const ExpandedPrompt& prompt,
                                      const nlohmann::json& scene_description);

}  // namespace demogen::expander_openai
