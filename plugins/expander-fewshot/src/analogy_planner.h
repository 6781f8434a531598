// expander-fewshot: planning a task by analogy with few-shot examples.
//
// The planner sees the expanded prompt, the scene of the episode to plan (named bodies,
// sites, joints, the hand's start) and the few-shot examples the host gave it. It never sees
// a task's expert or success predicate, and for a zero-shot task no example of that task
// exists to copy. It picks the examples about the same object, scores them by action and
// context, and adapts the best applicable one:
//   - entities: the same name (never renamed); an example whose entities the scene lacks does
//     not apply.
//   - offsets: re-expressed in the frame of the entity's articulation (an articulated body
//     turns with its joint), or for a free object in the frame of its goal direction; an
//     antonym action mirrors them along the articulation's direction of motion.
//   - obstacles, from geometry alone (no name or purpose is read): a run of the example's
//     moves (all free or all in contact) whose straight path meets one of its scene's
//     free-standing slabs (demogen/kinematics.h StandingSlabs) is a detour; where the straight
//     path from where the run starts to where it ends meets no slab of the new scene, the
//     detour's waypoints are dropped. Clearance waypoints over a slab (free moves) or around
//     it (moves in contact) are added when the new scene has slabs and the example's had none.
//   - reach: an approach (a free move on the way to another step) beyond the hand's reach by
//     more than the reach margin is pulled onto the edge of it; every other target at plan
//     time must lie inside the hand's reach (within the margin), or the plan is refused.
//   - a pull no example makes: an antonym of a push whose mirrored approach would pass the
//     fingers through the scene (the hand inside the part) is refused; the planner then
//     composes the pull from an example that pulls some part (its approach and engagement,
//     carried in the frames the two motions set and moved until the fingers fit and catch the
//     part) and the entity's own slide or arc to the goal marker (README, rule 6).
// When no rule covers a difference the planner says so instead of guessing.
#pragma once

#include <string>
#include <vector>

#include "demogen/prompt_expander.h"
#include "demogen/scene.h"
#include "demogen/status.h"
#include "demogen/types.h"
#include "lexicon.h"

namespace demogen::expander_fewshot {

/// Tunables of the adaptation rules, from the plugin's config.
struct PlannerSettings {
  double wall_margin = 0.03;       // free space kept between the fingers and a wall (metres)
  double reach_margin = 0.02;      // how far a target may lie outside the hand's box
};

/// Plans `prompt` in `scene` from `examples`. InvalidArgument with the reason when no example
/// applies or the adapted plan is unreachable.
Expected<MotionPlan> PlanByAnalogy(const ExpandedPrompt& prompt, const Scene& scene,
                                   const std::vector<PlanExample>& examples, const Lexicon& lexicon,
                                   const PlannerSettings& settings);

}  // namespace demogen::expander_fewshot
