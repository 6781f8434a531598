// policy-lcbc: the pauses of a demonstration, the steps where the hand stays put, and the steps
// whose actions the training targets are read from once the pauses are cut out. Torch-free, so
// it is tested on its own.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace demogen::policy_lcbc {

/// When a demonstration pauses: the hand (state[0:3], metres) stays within `radius_m` of where it
/// is and the gripper reading (state[3]) within `openness` of its value, for `steps` steps.
struct PauseRule {
  int steps = 0;  // 0: no step is a pause
  double radius_m = 0.01;
  double openness = 0.1;
};

/// The steps of an episode of `length` actions whose actions the targets are read from, in
/// order: every step but those of a pause the hand leaves later in the episode. Where hand and
/// gripper stay within the rule of their values at a step t over the states t ... t + steps
/// (cut at the episode's end), the actions t ... t + steps - 1 are a pause (they kept the hand
/// there; what the next one does shows only later). A pause is cut only when the hand leaves it
/// for good: `steps` steps after its last step the hand is farther than the radius from where it
/// was then; a pause the hand comes back to (a jolt, an expert's exploration noise during its
/// hold after success) and one that lasts to the episode's end are kept. All steps when
/// rule.steps is 0, a state has fewer than 4 values, or there are fewer states than actions.
std::vector<int64_t> KeptSteps(const std::vector<std::vector<double>>& states, size_t length, const PauseRule& rule);

/// The steps whose actions form the target of pair t, a chunk of `chunk` actions: from the first
/// kept step at or after t, the next kept steps, the last repeated past the end. With every step
/// kept, t, t + 1, ... as without pauses.
std::vector<int64_t> TargetSteps(const std::vector<int64_t>& kept, int64_t t, int64_t chunk);

}  // namespace demogen::policy_lcbc
