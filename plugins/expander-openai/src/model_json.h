// expander-openai: the JSON a model reads and writes, to and from demogen types.
//
// The model sees a compact scene (DescribeScene) and answers with JSON objects: an expansion
// {"expanded", "objects", "actions", "context"} or a plan {"steps": [...], "rationale"}. The
// parsers check every field and name the one that is wrong; the few-shot examples go through
// the same parsers, so a shipped example cannot drift from what a reply must look like.
#pragma once

#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "demogen/scene.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::expander_openai {

/// Compact JSON text; invalid UTF-8 is replaced rather than thrown on.
std::string Dump(const nlohmann::json& value);

/// The message of a JSON parse failure, shortened (a parse error quotes what it read).
std::string JsonErrorText(const nlohmann::json::exception& error);

/// `text` shortened to `limit` characters (with "..." and the full length when cut), in
/// double quotes, for error messages.
std::string Quote(const std::string& text, size_t limit = 300);

/// The JSON object of a model reply: the whole reply, or the inside of a ``` / ```json fence.
/// InvalidArgument when no JSON object can be read.
Expected<nlohmann::json> ParseReplyObject(const std::string& content);

/// Reads an expansion object. InvalidArgument naming the field when `expanded` is not a
/// non-empty string, `objects` or `actions` not a non-empty array of non-empty strings, or
/// `context` (optional) not an array of strings.
Expected<ExpandedPrompt> ParseExpansion(const nlohmann::json& object, const std::string& instruction);

/// Reads a plan object. Every step needs a primitive of demogen::kPlanPrimitives; `entity` (default "")
/// must be empty or in `entities` unless `entities` is null; `offset` three finite numbers;
/// `gripper` in [-1, 1]; `gain` and `tolerance` finite and > 0; `max_steps` an integer >= 1.
/// Absent optional fields take PlanStep's defaults. At least one step.
Expected<MotionPlan> ParsePlan(const nlohmann::json& object, const std::set<std::string>* entities,
                               const std::string& scene_name);

/// The expansion as the object a reply holds.
nlohmann::json ExpansionToJson(const ExpandedPrompt& prompt);

/// The plan as the object a reply holds.
nlohmann::json PlanToJson(const MotionPlan& plan);

/// What a vision-language model would see of `scene`: the hand's start and workspace, bodies
/// with world positions, the world bounds of their visible geoms and their joints (type,
/// world axis, range), and sites with their world positions. Millimetre precision.
nlohmann::json DescribeScene(const Scene& scene);

/// The names a plan step may use as `entity` in a scene description: bodies and sites.
std::set<std::string> EntityNames(const nlohmann::json& scene_description);

}  // namespace demogen::expander_openai
