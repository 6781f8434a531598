// demogen/core/tasks/plan_derivation.h: the plan a few-shot task demonstrates, extracted from
// what its own scripted expert does.
//
// A planner learns from few-shot examples written in the plan vocabulary of demogen/plan.h.
// Those examples are not written by hand: DeriveExamplePlan runs the task's expert (no noise)
// at the example layout on a real simulator and cuts the executed trajectory into plan steps.
//   - Segments: maximal runs of control steps in one expert phase, split again where the
//     gripper command changes sign; runs shorter than `min_segment` steps join the one before.
//     A sign change of the gripper command becomes a holding step ("grip" / "release") that
//     lasts as long as the fingers took to settle in the run, except between two free moves
//     (`fingers_on_the_way`): there the next move carries the new command and the hand goes on.
//   - A segment whose hand path strays more than `path_tolerance` from its straight chord is
//     cut at the farthest point (Douglas-Peucker), each piece no shorter than `min_segment`.
//   - Free moves that begin after the first success (the expert's retreat) are dropped
//     (`trim_after_success`); a push past the edge of success stays.
//   - The manipulated body: the jointed body whose points (its sites, its geoms' centres and
//     those of the jointless bodies under it) moved most over the run; none when nothing moved
//     more than 1 cm (a reach).
//   - Each step's target is where the expert aimed the hand at the segment's last step when
//     the hand came within 5 cm of that aim (the step then ends as near it as the expert's hand
//     was), else where the hand was (an aim far beyond, "climb toward z = 1", is a direction,
//     not a place). It is relative to an entity of the scene: the manipulated body's site
//     nearest to the hand when the body first moved (its origin only when it carries no site);
//     for a segment in contact, when the body moved toward the goal marker over the run, the
//     goal marker; with no manipulated body, the goal marker (or the world when there is none).
//     The offset is taken from the entity where it was when the segment began.
//   - Except a point of the world: a segment in contact that drags a loose body (a free joint,
//     or several joints: a plate on two slides) toward aims that read neither the goal, the
//     object nor the hand's place on the table (asked by evaluating the phase's target with each
//     of them moved 5 cm in the observation), and that ends near its aim or where the expert
//     changes phase by a test that does not read the goal, goes to that point of the world
//     (entity ""): the expert fixed it whatever the layout (plate-slide-back drags the plate
//     toward (0.15, 0.55) until the hand is past y = 0.6). A planner carries such a point from
//     where the object stood (expander-fewshot, rule 9).
//   - Primitive from what happened: "push" when the segment moved a jointed body, "slide" when
//     it moved a free one, "descend" for a free move mostly downward, else "move". Gripper: the
//     segment's mean command (a free move during which the sign changed keeps the old one and
//     is followed by the hold step; a segment in contact is preceded by it); gain: the expert
//     phase's; tolerance: as above for an aim, else the distance the hand travelled in the
//     segment's last two steps within [0.01, 0.03], and 0.01 for the last step; max_steps: what
//     the expert took, times `budget_factor`, plus `budget_slack`.
//   - Nothing marks a step as going around an obstacle: a planner finds detours from the
//     scene's geometry (expander-fewshot: a run of moves whose straight path meets a slab).
// The run goes on for `after_success` steps past the first step the task's success predicate
// holds (where the expert settles, not the edge of success). Targets are clipped to the
// gripper's mocap box, 5 cm inside it across the table (x, y), where other layouts move the
// entity a target is relative to. FailedPrecondition when
// the expert does not accomplish the task at that layout within the horizon.
#pragma once

#include <cstdint>

#include "demogen/core/tasks/task_env.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core::tasks {

/// The revision of the rules above: raised whenever a change to them changes the plans they
/// derive. A stage cache keys generated demos by it (the engine's code is not otherwise hashed).
inline constexpr int kDerivationRevision = 4;

struct DerivationSettings {
  int min_segment = 3;
  double budget_factor = 1.5;
  int budget_slack = 20;
  int after_success = 20;
  double path_tolerance = 0.01;       // Douglas-Peucker tolerance
  bool trim_after_success = true;     // drop the free moves that begin after the first success
  bool fingers_on_the_way = true;     // no hold for a grip change between two free moves
};

/// The plan `env`'s task demonstrates at the layout of `seed`, from one noiseless run of its
/// scripted expert on `env`'s simulator. Deterministic for a backend. The rationale names the
/// run (task, seed, steps, manipulated body).
Expected<MotionPlan> DeriveExamplePlan(TaskEnv& env, uint64_t seed, const DerivationSettings& settings = {});

}  // namespace demogen::core::tasks
