// Fuzz target: a chat model's reply as expander-openai reads it (the whole reply, or the
// JSON object inside a ``` fence), parsed as a prompt expansion and as a motion plan, with and
// without the scene's entity names to check against; what parses is written back and read
// again (the round trip a few-shot example goes through).
#include <set>
#include <string>

#include "fuzz_target.h"
#include "model_json.h"

DEMOGEN_FUZZ_TARGET(data, size) {
  namespace x = demogen::expander_openai;
  const std::string reply(reinterpret_cast<const char*>(data), size);
  auto object = x::ParseReplyObject(reply);
  if (!object.ok()) return 0;
  if (auto expansion = x::ParseExpansion(*object, "open the door"); expansion.ok()) {
    (void)x::ParseExpansion(x::ExpansionToJson(*expansion), "open the door");
    (void)x::Dump(x::ExpansionToJson(*expansion));
  }
  const std::set<std::string> entities = {"handle", "door", "hand", "goal"};
  (void)x::ParsePlan(*object, nullptr, "door-open");
  if (auto plan = x::ParsePlan(*object, &entities, "door-open"); plan.ok()) {
    (void)x::ParsePlan(x::PlanToJson(*plan), &entities, "door-open");
    (void)x::Dump(x::PlanToJson(*plan));
  }
  return 0;
}
