// demogen/core/tasks/demo_judge.h: the automatic analogue of the paper's Table 3 for one
// generated demo whose labelled actions were replayed in the simulator.
//
// The judge reads the scene (bodies, joints, sites, the goal marker it shows), the expanded
// prompt (its objects and actions) and the replay's readouts; it never reads a task's success
// predicate, goal rule, expert or plan. Its three verdicts, after the paper's human raters:
//   physical      the replay keeps physical laws: actions finite and in [-1, 1], every
//                 limited joint within its range (a tolerance of its span), no free object's
//                 geometry or fingertip below the top of a fixed box it lies over by more than
//                 `penetration_m`, no body jumping more than `max_step_motion_m` in one
//                 control step.
//   consistent    what moved is what the prompt names, the way it names: the prompt's object
//                 is found in the scene (a body, geometry or site whose name holds the word,
//                 with the moving bodies under it; else the scene's one free object; else the
//                 goal marker it names, which the hand is to reach), and it moved: a jointed
//                 part (its body's one joint, with a range) along its joint toward the value
//                 that brings it nearest the goal marker (forward kinematics over the range),
//                 or without a marker toward the end of its range it started farther from (an
//                 action changes the state the scene shows); any other object, or the hand,
//                 toward the goal marker.
//   accomplished  it moved far enough: a jointed part at least `goal_progress` of the way to
//                 the goal's joint value (`progress` of the way to the far end without a
//                 marker); an object or the hand to within `goal_fraction` of its starting
//                 distance from the goal marker, and within `goal_radius_m` of it.
#pragma once

#include <string>
#include <vector>

#include "demogen/scene.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core::tasks {

struct JudgeSettings {
  double action_tolerance = 1e-6;    // |a| above 1 + this is a fault
  double joint_limit_fraction = 0.5;  // of a joint's span, beyond its range (MuJoCo's limits are soft)
  double penetration_m = 0.015;
  double max_step_motion_m = 0.05;   // a body's displacement in one control step
  double min_motion_fraction = 0.05;  // of a joint's span: below it the part did not move
  double min_motion_m = 0.01;        // an object or the hand: below it, it did not move
  double progress = 0.15;            // of the way to the joint's other end (no goal marker)
  double goal_progress = 0.5;        // of the way to the joint value nearest the goal marker
  double goal_fraction = 0.35;       // of the starting distance from the goal marker
  double goal_radius_m = 0.1;
};

/// What the judge found for one demo.
struct DemoVerdict {
  bool physical = false;
  bool consistent = false;
  bool accomplished = false;
  std::vector<std::string> faults;  // physical faults, the first of each kind
  std::string subject;              // what the prompt's object was found as ("joint door_hinge of door_link")
  std::string why;                  // the consistency and accomplishment reasoning, one line
  double measure = 0;               // progress toward the joint's end, or goal distance ratio

  bool accepted() const { return physical && consistent && accomplished; }
};

/// Judges a replay: `readouts[0]` is the state before the first action, readouts[t + 1] the
/// state after the control steps of action t (`steps_per_action` of them, each a readout;
/// readouts.size() == 1 + actions.size() * steps_per_action). `scene` is the scene with the
/// episode's layout applied; `goal_marker` the name of the site the scene shows the goal at
/// ("" when it shows none). InvalidArgument when the readouts do not fit the scene.
Expected<DemoVerdict> JudgeDemo(const Scene& scene, const std::string& goal_marker, const ExpandedPrompt& prompt,
                                const std::vector<Readout>& readouts, const std::vector<Action>& actions,
                                int steps_per_action, const JudgeSettings& settings = {});

}  // namespace demogen::core::tasks
