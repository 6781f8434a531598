// generator-render: the plugin's configuration, a plain struct with a Serialize visitor.
#pragma once

#include "demogen/config_struct.h"

namespace demogen::generator_render {

/// Settings of the render generator. Copyable and movable.
struct RenderGeneratorConfig {
  bool full_rate = true;
  int step_budget = 500;
  bool pose_video = true;
  double pose_hand_radius = 0.018;
  double pose_finger_radius = 0.008;
  bool record_oracle_actions = false;
  double epsilon = 0.0;
  int stall_steps = 0;
  double stall_cm = 0.5;

  template <typename Archive>
  void Serialize(Archive* a) {
    a->Visit(DEMOGEN_NVP(full_rate),
             "true: `video` holds a frame after reset and after every control step (80 Hz, what "
             "the dynamics labeler reads) and metadata `sampled_frames` lists the indices of the "
             "sampled clip; false: only the sampled clip is rendered and returned "
             "(request.max_frames frames every request.frame_skip control steps)");
    a->Visit(DEMOGEN_NVP(step_budget),
             "most control steps one demonstration may take over all plan steps (the task "
             "horizon); running out is reported in the metadata, not an error",
             Range{1, 100000});
    a->Visit(DEMOGEN_NVP(pose_video),
             "draw the pose video: the hand and both fingers on black frames, one per video frame");
    a->Visit(DEMOGEN_NVP(pose_hand_radius), "radius of the hand disc of the pose video in metres",
             Range{0.001, 0.2});
    a->Visit(DEMOGEN_NVP(pose_finger_radius),
             "radius of the finger strokes and tips of the pose video in metres", Range{0.001, 0.2});
    a->Visit(DEMOGEN_NVP(epsilon),
             "the data-collection noise of `demogen collect` (collect.epsilon), in the generated demo: "
             "at each control step, with this probability, the tracking action is replaced by a uniform "
             "draw in [-1, 1]^4 (hand and fingers; the controller corrects from where that leaves the "
             "hand), drawn from a stream seeded by the request's seed; 0 = the plan tracked exactly",
             Range{0, 1});
    a->Visit(DEMOGEN_NVP(stall_steps),
             "a moving plan step whose hand has moved less than stall_cm over its last stall_steps control "
             "steps ends there (status \"stalled\") and the next step begins, instead of pressing on to the "
             "step's max_steps: a hand blocked by a part or creeping toward a target it cannot reach is not "
             "shown for longer than this (a video whose frames do not change says nothing of when to go "
             "on). Read from the hand alone, never from the task; hold steps (grip, release) are never "
             "stalled; 0 = off (every step runs to its tolerance or its max_steps)",
             Range{0, 100000});
    a->Visit(DEMOGEN_NVP(stall_cm), "with stall_steps: how far (cm) the hand must move over stall_steps steps",
             Range{0.0, 100.0});
    a->Visit(DEMOGEN_NVP(record_oracle_actions),
             "ORACLE ABLATIONS ONLY: write the executed actions [dx, dy, dz, grip] into the "
             "metadata under \"oracle_actions\" and the true hand position and gripper openness "
             "of every frame [x, y, z, openness] under \"oracle_hand\"; a demo made with this on "
             "must be labelled as an oracle ablation, never as generated+<labeler>");
  }
};

}  // namespace demogen::generator_render
