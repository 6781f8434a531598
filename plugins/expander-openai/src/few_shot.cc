// expander-openai: few-shot examples and chat messages (see few_shot.h).
#include "few_shot.h"

#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "model_json.h"
#include "demogen/plan.h"

namespace demogen::expander_openai {
namespace {

using nlohmann::json;

// what Expand asks of the model (the paper's §2.1: key objects, actions and context, emphasised)
const char* kExpandSystemPrompt =
    "You are the vision-language model of DemoGen, a pipeline that teaches a robot arm a new "
    "table-top manipulation skill from a sentence. Expand the task description you are given for "
    "a video generator. First extract the key objects, the actions the task requires and the "
    "environment context (obstacles such as a wall, approach directions such as topdown or side). "
    "Then emphasise them: repeat the description unchanged and append each key action and context "
    "word, capitalised and in parentheses, as in \"Black metal safety door, door close, door lock, "
    "(Close), (Lock)\". Reply with one JSON object and nothing else: {\"expanded\": string, "
    "\"objects\": [string, ...], \"actions\": [string, ...], \"context\": [string, ...]}. "
    "objects and actions must not be empty; context may be empty.";

// the primitives as JSON strings, as the model is to write them: "move", "descend", ...
std::string QuotedPrimitives() {
  std::string out;
  for (const PlanPrimitive& p : kPlanPrimitives) out += (out.empty() ? "\"" : ", \"") + std::string(p.name) + "\"";
  return out;
}

std::string PlanSystemPrompt() {
  return "You are the motion planner of DemoGen. You are given an expanded task prompt and the "
         "scene the robot sees: the hand's start and workspace, bodies with their world positions, "
         "the bounds of what is visible of them and their joints (hinge or slide, with world axes "
         "and ranges), and named sites; metres, world frame, z up. Write a motion plan for the "
         "floating two-finger gripper as a short program of primitives, each moving the hand to a "
         "target point of a scene entity plus an offset. Reply with one JSON object and nothing "
         "else: {\"steps\": [{\"primitive\": one of [" +
         QuotedPrimitives() +
         "], \"entity\": the name of a body or site of the scene the target is relative to, or "
         "\"\" for an absolute target, \"offset\": [dx, dy, dz] in metres, \"gripper\": from -1 "
         "(open) to 1 (closed), held during the step, \"gain\": a number > 0 (action = gain * "
         "(target - hand)), \"tolerance\": metres, the step ends when the hand is this close to "
         "the target, \"max_steps\": control steps after which the step ends anyway, \"purpose\": optionally, why the step is there (\"clear the wall\")}, ...], "
         "\"rationale\": one sentence on how the plan follows from the scene}. Use only entity "
         "names that appear in the scene.";
}

Expected<FewShotExample> ParseExample(const json& object, const std::string& where) {
  if (!object.is_object()) return InvalidArgumentError(where + " must be a JSON object");
  FewShotExample out;
  auto instruction = object.find("instruction");
  if (instruction == object.end() || !instruction->is_string() || instruction->get<std::string>().empty()) {
    return InvalidArgumentError(where + ": field 'instruction' must be a non-empty string");
  }
  auto expansion = ParseExpansion(object, instruction->get<std::string>());
  if (!expansion.ok()) return expansion.status().WithPrefix(where);
  out.expansion = std::move(*expansion);

  // the scene the plan was written for, and the plan (checked against that scene)
  if (auto scene = object.find("scene"); scene != object.end() && !scene->is_null()) {
    if (!scene->is_object()) return InvalidArgumentError(where + ": field 'scene' must be an object");
    out.scene = *scene;
  }
  if (auto plan = object.find("plan"); plan != object.end() && !plan->is_null()) {
    if (!plan->is_object()) return InvalidArgumentError(where + ": field 'plan' must be an object");
    std::set<std::string> names = EntityNames(out.scene);
    std::string scene_name = "example";
    if (out.scene.contains("name") && out.scene["name"].is_string()) scene_name = out.scene["name"].get<std::string>();
    auto parsed = ParsePlan(*plan, out.scene.is_object() ? &names : nullptr, scene_name);
    if (!parsed.ok()) return parsed.status().WithPrefix(where + ": plan");
    parsed->task = out.expansion.instruction;
    out.plan = std::move(*parsed);
  }
  return out;
}

}  // namespace

Expected<std::vector<FewShotExample>> ParseExamples(const std::vector<std::string>& texts,
                                                    const std::string& source) {
  std::vector<FewShotExample> out;
  for (size_t i = 0; i < texts.size(); ++i) {
    std::string where = source + "[" + std::to_string(i) + "]";
    json object;
    try {
      object = json::parse(texts[i]);
    } catch (const json::exception& e) {
      return InvalidArgumentError(where + " is not valid JSON (" + JsonErrorText(e) + "): " + Quote(texts[i], 120));
    }
    DEMOGEN_ASSIGN_OR_RETURN(FewShotExample example, ParseExample(object, where));
    out.push_back(std::move(example));
  }
  return out;
}

Expected<std::vector<FewShotExample>> LoadExamplesFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("examples_file '" + path + "' cannot be opened; check the path");
  std::stringstream text;
  text << in.rdbuf();
  json document;
  try {
    document = json::parse(text.str());
  } catch (const json::exception& e) {
    return InvalidArgumentError("examples_file '" + path + "' is not valid JSON (" + JsonErrorText(e) + ")");
  }
  if (!document.is_array()) {
    return InvalidArgumentError("examples_file '" + path + "' must hold a JSON array of example objects");
  }
  std::vector<FewShotExample> out;
  for (size_t i = 0; i < document.size(); ++i) {
    DEMOGEN_ASSIGN_OR_RETURN(FewShotExample example,
                             ParseExample(document[i], "examples_file '" + path + "'[" + std::to_string(i) + "]"));
    out.push_back(std::move(example));
  }
  return out;
}

std::vector<ChatMessage> ExpandMessages(const std::vector<FewShotExample>& examples,
                                        const std::vector<KnownTask>& tasks, const std::string& instruction) {
  std::string system = kExpandSystemPrompt;
  if (!tasks.empty()) {
    system += " Also add \"task\": the name of the known task the description asks for, or \"\" if it is "
              "none of them. The known tasks (name: description):";
    for (const KnownTask& t : tasks) system += " " + t.name + ": " + t.instruction + ";";
  }
  std::vector<ChatMessage> messages = {{"system", system}};
  for (const FewShotExample& e : examples) {
    messages.push_back({"user", e.expansion.instruction});
    messages.push_back({"assistant", Dump(ExpansionToJson(e.expansion))});
  }
  messages.push_back({"user", instruction});
  return messages;
}

std::vector<ChatMessage> PlanMessages(const std::vector<FewShotExample>& examples,
                                      const ExpandedPrompt& prompt, const json& scene_description) {
  auto request = [](const ExpandedPrompt& p, const json& scene) {
    json r = {{"instruction", p.instruction}, {"prompt", ExpansionToJson(p)}};
    if (!scene.is_null()) r["scene"] = scene;
    return Dump(r);
  };
  std::vector<ChatMessage> messages = {{"system", PlanSystemPrompt()}};
  for (const FewShotExample& e : examples) {
    if (!e.plan) continue;
    messages.push_back({"user", request(e.expansion, e.scene)});
    messages.push_back({"assistant", Dump(PlanToJson(*e.plan))});
  }
  messages.push_back({"user", request(prompt, scene_description)});
  return messages;
}

FewShotExample ExampleOf(const PlanExample& example) {
  FewShotExample e;
  e.expansion.instruction = example.task.instruction;
  e.expansion.text = example.task.instruction;
  e.expansion.task = example.task.name;
  e.scene = DescribeScene(example.scene);
  e.plan = example.plan;
  return e;
}

}  // namespace demogen::expander_openai
