// expander-openai: the primitives a motion plan may use, in one place.
//
// The list is what the plan a model writes is checked against and what the planning prompt
// tells the model; demogen::PlanStep::primitive holds one of these names.
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace demogen::expander_openai {

/// The primitive names of demogen::PlanStep, in the order the prompt lists them.
inline constexpr std::array<std::string_view, 9> kPlanPrimitives = {
    "move", "descend", "grip", "release", "push", "pull", "press", "rotate", "slide"};

/// True when `name` is one of kPlanPrimitives.
inline bool IsPlanPrimitive(std::string_view name) {
  for (std::string_view p : kPlanPrimitives) {
    if (p == name) return true;
  }
  return false;
}

/// The primitives as a quoted, comma-separated list: "\"move\", \"descend\", ...".
inline std::string PlanPrimitiveList() {
  std::string out;
  for (std::string_view p : kPlanPrimitives) {
    out += (out.empty() ? "\"" : ", \"") + std::string(p) + "\"";
  }
  return out;
}

}  // namespace demogen::expander_openai
