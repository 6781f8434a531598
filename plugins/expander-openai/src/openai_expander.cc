// expander-openai: the PromptExpander kind on any OpenAI-compatible chat-completions endpoint
// (GLM-4 as in the paper, llama.cpp server, Ollama, vLLM).
//
// Expand sends a system prompt, the few-shot examples and the instruction, and reads the
// JSON expansion of the reply; Plan sends the expansion and a compact description of the
// scene (model_json.h) and reads a plan in demogen::PlanStep's vocabulary. Both replies are
// validated field by field. Creating the plugin only reads its config and examples; the
// server is contacted on the first call.
#include <algorithm>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "chat_client.h"
#include "demogen/plugin.h"
#include "demogen/prompt_expander.h"
#include "few_shot.h"
#include "model_json.h"
#include "openai_config.h"

namespace demogen::expander_openai {
namespace {

constexpr size_t kReplyQuoteLimit = 400;

/// Asks a chat model to expand instructions and plan motions. Not copyable or movable; one
/// instance serves one thread at a time (calls are serialised).
class OpenAiExpander final : public PromptExpander {
 public:
  /// Checks the config and reads the few-shot examples; contacts nobody.
  static Expected<std::unique_ptr<OpenAiExpander>> Create(HostContext& host, OpenAiExpanderConfig config) {
    if (config.endpoint.rfind("http://", 0) != 0 && config.endpoint.rfind("https://", 0) != 0) {
      return InvalidArgumentError("endpoint \"" + config.endpoint +
                                  "\" must be an http:// or https:// URL, e.g. \"http://127.0.0.1:8080/v1\"");
    }
    auto examples = config.examples_file.empty() ? ParseExamples(config.examples, "examples")
                                                 : LoadExamplesFile(config.examples_file);
    if (!examples.ok()) return examples.status();
    host.logger().Debug(std::to_string(examples->size()) + " few-shot examples" +
                        (config.examples_file.empty() ? std::string() : " from " + config.examples_file));
    return std::unique_ptr<OpenAiExpander>(new OpenAiExpander(host, std::move(config), std::move(*examples)));
  }

  // the host's vocabulary (named in Expand requests) and few-shot plans (added to Plan requests)
  Status Learn(const PlanningKnowledge& knowledge) override {
    tasks_ = knowledge.tasks;
    learned_.clear();
    for (const PlanExample& e : knowledge.examples) learned_.push_back(ExampleOf(e));
    return OkStatus();
  }

  Expected<ExpandedPrompt> Expand(const std::string& instruction) override {
    DEMOGEN_RETURN_IF_ERROR(CheckInstruction(instruction));
    DEMOGEN_ASSIGN_OR_RETURN(ChatReply reply, client_.Complete(ExpandMessages(examples_, tasks_, instruction)));

    // the reply must be a valid expansion
    auto object = ParseReplyObject(reply.content);
    if (!object.ok()) return ReplyError("expansion", object.status(), reply);
    auto prompt = ParseExpansion(*object, instruction);
    if (!prompt.ok()) return ReplyError("expansion", prompt.status(), reply);
    if (!prompt->task.empty() &&
        std::none_of(tasks_.begin(), tasks_.end(), [&](const KnownTask& t) { return t.name == prompt->task; })) {
      return ReplyError("expansion", InvalidArgumentError("field 'task' names '" + prompt->task + "', not a known task"), reply);
    }
    host_.logger().Debug("expanded: " + prompt->text);
    return prompt;
  }

  Expected<MotionPlan> Plan(const ExpandedPrompt& prompt, const Scene& scene) override {
    if (prompt.text.empty() && prompt.instruction.empty()) {
      return InvalidArgumentError("the prompt to plan for is empty; call Expand first");
    }
    if (scene.bodies.empty() && scene.sites.empty()) {
      return InvalidArgumentError("scene '" + scene.name + "' has no bodies or sites to plan with");
    }
    nlohmann::json description = DescribeScene(scene);
    std::vector<FewShotExample> examples = examples_;
    examples.insert(examples.end(), learned_.begin(), learned_.end());
    DEMOGEN_ASSIGN_OR_RETURN(ChatReply reply, client_.Complete(PlanMessages(examples, prompt, description)));

    // the reply must be a valid plan over this scene's entities
    auto object = ParseReplyObject(reply.content);
    if (!object.ok()) return ReplyError("plan", object.status(), reply);
    std::set<std::string> entities = EntityNames(description);
    auto plan = ParsePlan(*object, &entities, scene.name);
    if (!plan.ok()) return ReplyError("plan", plan.status(), reply);
    if (plan->task.empty()) plan->task = prompt.instruction;
    host_.logger().Debug("planned " + std::to_string(plan->steps.size()) + " steps for '" + plan->task + "'");
    return plan;
  }

 private:
  OpenAiExpander(HostContext& host, OpenAiExpanderConfig config, std::vector<FewShotExample> examples)
      : host_(host),
        max_instruction_chars_(config.max_instruction_chars),
        model_(config.model),
        examples_(std::move(examples)),
        client_(std::move(config), host.logger()) {}

  Status CheckInstruction(const std::string& instruction) const {
    if (instruction.find_first_not_of(" \t\r\n") == std::string::npos) {
      return InvalidArgumentError("the instruction is empty; give a task sentence such as \"open the door\"");
    }
    if (instruction.size() > static_cast<size_t>(max_instruction_chars_)) {
      return InvalidArgumentError("the instruction has " + std::to_string(instruction.size()) +
                                  " characters; the limit is max_instruction_chars = " +
                                  std::to_string(max_instruction_chars_));
    }
    return OkStatus();
  }

  // an invalid reply: what is wrong and what the model said
  Status ReplyError(const char* what, const Status& problem, const ChatReply& reply) const {
    std::string cut = reply.finish_reason == "length" ? " (the reply was cut at max_tokens)" : "";
    return InvalidArgumentError("model \"" + model_ + "\" gave an invalid " + what + ": " + problem.message() + cut +
                                "; reply: " + Quote(reply.content, kReplyQuoteLimit));
  }

  HostContext& host_;
  int max_instruction_chars_;
  std::string model_;
  std::vector<FewShotExample> examples_;  // the handwritten ones of the config
  std::vector<KnownTask> tasks_;           // from Learn
  std::vector<FewShotExample> learned_;    // the host's few-shot tasks, from Learn
  ChatClient client_;
};

}  // namespace
}  // namespace demogen::expander_openai

DEMOGEN_PLUGIN(demogen::expander_openai::OpenAiExpander, demogen::PromptExpander,
               demogen::expander_openai::OpenAiExpanderConfig, "expander-openai", "0.1.0",
               "Expands and plans through an OpenAI-compatible chat endpoint (GLM-4, llama.cpp, Ollama, vLLM)", 0);
DEMOGEN_PLUGIN_LIBRARY();
