// acme.keyword-expander: a prompt expander that emphasises the words of a vocabulary it is
// configured with, and plans a reach to the scene body named by the first key object.
#include <algorithm>
#include <cctype>
#include <sstream>
#include <string>
#include <vector>

#include "demogen/plugin.h"
#include "demogen/prompt_expander.h"

namespace acme {

struct KeywordConfig {
  std::vector<std::string> vocabulary = {"door", "drawer", "window", "button", "faucet", "open", "close", "press"};
  double hover = 0.1;
  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(vocabulary), "words to emphasise when they occur in an instruction");
    a->Visit(DEMOGEN_NVP(hover), "height above the object where the planned reach ends (m)",
             demogen::Range{0.0, 0.5});
  }
};

class KeywordExpander final : public demogen::PromptExpander {
 public:
  KeywordExpander(demogen::HostContext& host, KeywordConfig config) : host_(host), config_(std::move(config)) {}

  demogen::Expected<demogen::ExpandedPrompt> Expand(const std::string& instruction) override {
    demogen::ExpandedPrompt prompt;
    prompt.instruction = instruction;
    prompt.text = instruction;
    // every vocabulary word of the instruction, in order, emphasised as "(Word)"
    std::istringstream words(instruction);
    for (std::string w; words >> w;) {
      std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return std::tolower(c); });
      w.erase(std::remove_if(w.begin(), w.end(), [](unsigned char c) { return !std::isalnum(c); }), w.end());
      if (std::find(config_.vocabulary.begin(), config_.vocabulary.end(), w) == config_.vocabulary.end()) continue;
      prompt.objects.push_back(w);
      std::string shown = w;
      shown[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(shown[0])));
      prompt.text += ", (" + shown + ")";
    }
    if (prompt.objects.empty()) {
      return demogen::InvalidArgumentError("no vocabulary word in \"" + instruction + "\"");
    }
    host_.logger().Debug("expanded: " + prompt.text);
    return prompt;
  }

  demogen::Expected<demogen::MotionPlan> Plan(const demogen::ExpandedPrompt& prompt,
                                              const demogen::Scene& scene) override {
    // reach above the first scene body whose name contains a key word
    for (const std::string& word : prompt.objects) {
      for (const demogen::Body& body : scene.bodies) {
        if (body.name.find(word) == std::string::npos) continue;
        demogen::MotionPlan plan;
        plan.task = prompt.instruction;
        plan.rationale = "reach above '" + body.name + "'";
        demogen::PlanStep reach;
        reach.primitive = "move";
        reach.entity = body.name;
        reach.offset = {0, 0, config_.hover};
        plan.steps.push_back(reach);
        return plan;
      }
    }
    return demogen::InvalidArgumentError("no scene body matches any key word of \"" + prompt.instruction + "\"");
  }

 private:
  demogen::HostContext& host_;
  KeywordConfig config_;
};

}  // namespace acme

DEMOGEN_PLUGIN(acme::KeywordExpander, demogen::PromptExpander, acme::KeywordConfig, "acme.keyword-expander",
               "1.0.0", "Emphasises vocabulary words and plans a reach to the named body",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN_LIBRARY();
