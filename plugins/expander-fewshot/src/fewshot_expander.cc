// expander-fewshot: the offline PromptExpander. Expand reads a sentence against the task
// vocabulary and synonym rules and emphasises it in the style of its handwritten examples
// (the paper's Table 1); Plan adapts the few-shot examples the host gave to Learn
// (analogy_planner.h). It never contacts anything and never sees an expert or a success
// predicate: PlanningKnowledge carries only words, scenes and few-shot plans.
#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "analogy_planner.h"
#include "demogen/plugin.h"
#include "demogen/prompt_expander.h"
#include "fewshot_config.h"
#include "lexicon.h"

namespace demogen::expander_fewshot {
namespace {

constexpr size_t kMaxInstructionChars = 2000;
constexpr size_t kClosestTasks = 3;

std::string Join(const std::vector<std::string>& v, const std::string& sep = ", ") {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}
template <typename Set>
std::string JoinSet(const Set& s) {
  return Join(std::vector<std::string>(s.begin(), s.end()));
}

/// One handwritten example split at "=>", with its emphasised words.
struct StyleExample {
  std::string instruction;
  std::string expansion;
  std::vector<std::string> emphasised;  // lower case, in order
};

Expected<std::vector<StyleExample>> ParseExamples(const std::vector<std::string>& texts) {
  std::vector<StyleExample> out;
  for (size_t i = 0; i < texts.size(); ++i) {
    const std::string& t = texts[i];
    size_t arrow = t.find("=>");
    if (arrow == std::string::npos) {
      return InvalidArgumentError("examples[" + std::to_string(i) + "] \"" + t +
                                  "\" has no \"=>\"; write \"instruction => instruction, (Emphasis), ...\"");
    }
    StyleExample e;
    e.instruction = t.substr(0, arrow);
    e.expansion = t.substr(arrow + 2);
    e.instruction.erase(e.instruction.find_last_not_of(' ') + 1);
    e.expansion.erase(0, e.expansion.find_first_not_of(' '));
    for (size_t p = e.expansion.find('('); p != std::string::npos; p = e.expansion.find('(', p + 1)) {
      size_t q = e.expansion.find(')', p);
      if (q == std::string::npos) return InvalidArgumentError("examples[" + std::to_string(i) + "]: unclosed '('");
      std::string w = e.expansion.substr(p + 1, q - p - 1);
      for (char& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      e.emphasised.push_back(w);
    }
    out.push_back(std::move(e));
  }
  return out;
}

class FewShotExpander final : public PromptExpander {
 public:
  static Expected<std::unique_ptr<FewShotExpander>> Create(HostContext& host, FewShotExpanderConfig config) {
    DEMOGEN_ASSIGN_OR_RETURN(Lexicon lexicon, Lexicon::Create(config.synonyms, config.antonyms, config.stopwords));
    DEMOGEN_ASSIGN_OR_RETURN(std::vector<StyleExample> style, ParseExamples(config.examples));
    PlannerSettings settings{config.wall_margin, config.reach_margin};
    return std::unique_ptr<FewShotExpander>(new FewShotExpander(host, std::move(lexicon), std::move(style), settings));
  }

  Status Learn(const PlanningKnowledge& knowledge) override {
    std::vector<KnownTask> tasks = knowledge.tasks;
    for (const PlanExample& e : knowledge.examples) {
      bool known = false;
      for (const KnownTask& t : tasks) known = known || t.name == e.task.name;
      if (!known) tasks.push_back(e.task);
    }
    Lexicon lexicon = lexicon_;
    DEMOGEN_RETURN_IF_ERROR(lexicon.SetTasks(tasks));
    // learn which kinds of words the examples emphasise, then check each is reproduced
    emphasise_actions_ = emphasise_context_ = emphasise_objects_ = false;
    for (const StyleExample& e : style_) {
      Reading r = lexicon.Read(e.instruction);
      for (const std::string& w : e.emphasised) {
        auto in = [&](const std::vector<std::string>& v) { return std::find(v.begin(), v.end(), w) != v.end(); };
        emphasise_actions_ = emphasise_actions_ || in(r.actions);
        emphasise_context_ = emphasise_context_ || in(r.context);
        emphasise_objects_ = emphasise_objects_ || in(r.objects);
      }
    }
    for (const StyleExample& e : style_) {
      // an example is checked when the vocabulary knows every word it emphasises
      bool readable = std::all_of(e.emphasised.begin(), e.emphasised.end(), [&](const std::string& w) {
        return lexicon.actions().count(w) || lexicon.objects().count(w) || lexicon.context().count(w);
      });
      std::vector<std::string> got = Emphasis(lexicon.Read(e.instruction));
      if (readable && got != e.emphasised) {
        return InvalidArgumentError("few-shot example \"" + e.instruction + "\" emphasises (" + Join(e.emphasised, "), (") +
                                    ") but this vocabulary reads (" + Join(got, "), (") +
                                    "); fix the example or the synonyms so they agree");
      }
    }
    lexicon_ = std::move(lexicon);
    examples_ = knowledge.examples;
    learned_ = true;
    std::string names;
    for (const PlanExample& e : examples_) names += (names.empty() ? "" : ", ") + e.task.name;
    host_.logger().Debug("learned " + std::to_string(tasks.size()) + " tasks, examples: " + (names.empty() ? "none" : names));
    return OkStatus();
  }

  Expected<ExpandedPrompt> Expand(const std::string& instruction) override {
    if (instruction.find_first_not_of(" \t\n") == std::string::npos) {
      return InvalidArgumentError("the instruction is empty; say what to do, e.g. \"open the drawer\"");
    }
    if (instruction.size() > kMaxInstructionChars) {
      return InvalidArgumentError("the instruction is " + std::to_string(instruction.size()) + " characters; keep it under " +
                                  std::to_string(kMaxInstructionChars));
    }
    if (!learned_) return FailedPreconditionError("no task vocabulary yet; the host must call Learn before Expand");
    Reading r = lexicon_.Read(instruction);
    std::string closest = Join(lexicon_.ClosestTasks(instruction, kClosestTasks));
    if (r.objects.empty()) {
      std::string hint;
      for (const std::string& w : r.unknown) {
        std::string c = lexicon_.ClosestWord(w);
        if (!c.empty()) hint += " (did you mean '" + c + "' for '" + w + "'?)";
      }
      return InvalidArgumentError("\"" + instruction + "\" names no object I know" + hint + "; known objects: " +
                                  JoinSet(lexicon_.objects()) + "; known actions: " + JoinSet(lexicon_.actions()) +
                                  "; closest known tasks: " + closest);
    }
    std::vector<TaskMatch> ranked = lexicon_.Rank(r);
    if (ranked.empty()) {
      return InvalidArgumentError("\"" + instruction + "\" names " + Join(r.objects) + " but no known task is about " +
                                  (r.objects.size() == 1 ? "it" : "them") + "; closest known tasks: " + closest);
    }
    if (ranked.size() > 1 && ranked[0].score == ranked[1].score) {
      return InvalidArgumentError("\"" + instruction + "\" fits '" + ranked[0].task + "' and '" + ranked[1].task +
                                  "' equally well; say which (\"" + lexicon_.Find(ranked[0].task)->task.instruction +
                                  "\" or \"" + lexicon_.Find(ranked[1].task)->task.instruction + "\")");
    }
    ExpandedPrompt p;
    p.instruction = instruction;
    p.objects = r.objects;
    p.actions = r.actions;
    p.context = r.context;
    p.task = ranked[0].task;
    p.text = instruction;
    for (const std::string& w : Emphasis(r)) p.text += ", (" + Capitalised(w) + ")";
    host_.logger().Debug("expanded \"" + instruction + "\" -> \"" + p.text + "\" (task " + p.task + ")");
    return p;
  }

  Expected<MotionPlan> Plan(const ExpandedPrompt& prompt, const Scene& scene) override {
    if (!learned_) return FailedPreconditionError("no few-shot examples yet; the host must call Learn before Plan");
    return PlanByAnalogy(prompt, scene, examples_, lexicon_, settings_);
  }

 private:
  FewShotExpander(HostContext& host, Lexicon lexicon, std::vector<StyleExample> style, PlannerSettings settings)
      : host_(host), lexicon_(std::move(lexicon)), style_(std::move(style)), settings_(settings) {}

  // the emphasised words of a reading, in the categories the examples emphasise
  std::vector<std::string> Emphasis(const Reading& r) const {
    std::vector<std::string> out;
    if (emphasise_objects_) out.insert(out.end(), r.objects.begin(), r.objects.end());
    if (emphasise_actions_) out.insert(out.end(), r.actions.begin(), r.actions.end());
    if (emphasise_context_) out.insert(out.end(), r.context.begin(), r.context.end());
    return out;
  }

  HostContext& host_;
  Lexicon lexicon_;
  std::vector<StyleExample> style_;
  PlannerSettings settings_;
  std::vector<PlanExample> examples_;
  bool learned_ = false;
  bool emphasise_actions_ = true, emphasise_context_ = true, emphasise_objects_ = false;
};

}  // namespace
}  // namespace demogen::expander_fewshot

DEMOGEN_PLUGIN(demogen::expander_fewshot::FewShotExpander, demogen::PromptExpander,
               demogen::expander_fewshot::FewShotExpanderConfig, "expander-fewshot", "0.1.0",
               "Offline few-shot prompt expander and planner by analogy with the few-shot tasks (the default)",
               DEMOGEN_PLUGIN_FLAG_DETERMINISTIC);
DEMOGEN_PLUGIN_LIBRARY();
