// demogen/plan.h: the motion-plan primitives and how a plan is executed.
//
// This is the contract every planner (PromptExpander::Plan) targets and every physics-grounded
// generator implements:
//   - Steps run in order. A step's target is the world position of its `entity` plus its
//     `offset`: the entity is a Scene site name, else a Scene body name (the body origin),
//     read from the simulator's Readout at every control step, so moving entities are
//     tracked; "" makes the offset an absolute world point.
//   - Each control step: action = clip(gain * (target - hand), -1, 1) per axis (hand =
//     Readout::hand), grip = clip(step.gripper, -1, 1); the mocap moves as MetaWorld's action
//     scale does, mocap += 0.01 * action, clipped to [gripper.mocap_low, mocap_high]; then
//     Simulator::Step(Control{mocap, grip}).
//   - A tracking step ends "completed" as soon as |hand - target| < tolerance (checked before
//     each control step, so it may take none), "timed_out" after max_steps control steps. A
//     generator may also end one early when the hand stops moving ("stalled": generator-render's
//     stall_steps, off by default).
//   - A holding step keeps the mocap where it is, sets the gripper, and runs exactly max_steps
//     control steps ("completed"); its entity is checked but its target is not used.
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace demogen {
inline namespace v1 {

/// How a primitive drives the hand.
enum class PlanMotion {
  kTrack,  // move toward the (possibly moving) target until within tolerance or max_steps
  kHold,   // keep the mocap still and set the gripper for max_steps
};

/// One primitive a PlanStep may name, and its motion.
struct PlanPrimitive {
  std::string_view name;
  PlanMotion motion;
  std::string_view meaning;
};

/// Every primitive a plan may use. The contact primitives track their target exactly like
/// "move"; their names say what the planner means, the physics does the rest.
inline constexpr std::array<PlanPrimitive, 9> kPlanPrimitives = {{
    {"move", PlanMotion::kTrack, "go to the target through free space"},
    {"descend", PlanMotion::kTrack, "approach the target from above"},
    {"grip", PlanMotion::kHold, "stay in place and close the gripper (gripper = +1)"},
    {"release", PlanMotion::kHold, "stay in place and open the gripper (gripper = -1)"},
    {"push", PlanMotion::kTrack, "move to the target while in contact, pushing"},
    {"pull", PlanMotion::kTrack, "move to the target while hooked or gripping, pulling"},
    {"press", PlanMotion::kTrack, "move into the target along a button's axis"},
    {"rotate", PlanMotion::kTrack, "move along an arc point (a handle about its hinge)"},
    {"slide", PlanMotion::kTrack, "move an object along a surface to the target"},
}};

/// The primitive named `name`, or nullptr.
inline const PlanPrimitive* FindPlanPrimitive(std::string_view name) {
  for (const PlanPrimitive& p : kPlanPrimitives) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

/// The primitive names, comma-separated: "move, descend, ...".
inline std::string PlanPrimitiveNames() {
  std::string out;
  for (const PlanPrimitive& p : kPlanPrimitives) out += (out.empty() ? "" : ", ") + std::string(p.name);
  return out;
}

}  // namespace v1
}  // namespace demogen
