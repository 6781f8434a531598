// policy-lcbc: the pauses of a demonstration and the steps the targets are read from.
#include "pauses.h"

#include <algorithm>
#include <cmath>

namespace demogen::policy_lcbc {

std::vector<int64_t> KeptSteps(const std::vector<std::vector<double>>& states, size_t length, const PauseRule& rule) {
  std::vector<int64_t> all(length);
  for (size_t t = 0; t < length; ++t) all[t] = static_cast<int64_t>(t);
  if (rule.steps <= 0 || states.size() < length) return all;
  for (size_t t = 0; t < length; ++t) {
    if (states[t].size() < 4) return all;
  }
  const size_t window = static_cast<size_t>(rule.steps);
  auto hand_distance = [&](size_t a, size_t b) {
    double d = 0;
    for (int k = 0; k < 3; ++k) d += (states[a][k] - states[b][k]) * (states[a][k] - states[b][k]);
    return std::sqrt(d);
  };
  // paused[t]: the action at t is one of a window over which hand and gripper stayed near where they were
  std::vector<bool> paused(length, false);
  for (size_t t = 0; t < length; ++t) {
    bool still = true;
    for (size_t s = t + 1; s <= std::min(length - 1, t + window) && still; ++s) {
      still = hand_distance(s, t) < rule.radius_m && std::abs(states[s][3] - states[t][3]) < rule.openness;
    }
    // the actions t ... t + window - 1 kept the hand there (what the action at t + window does
    // shows only in the states after the window); a window cut by the episode's end runs to it
    if (still) {
      const size_t last = t + window <= length - 1 ? t + window - 1 : length - 1;
      for (size_t s = t; s <= last; ++s) paused[s] = true;
    }
  }
  // a pause is cut only where the hand leaves it for good: `window` steps after the pause's
  // last step it is farther than the radius from where it paused (a jolt the hand comes back
  // from, an expert's noise during its hold after success, leaves the hold as it is); a pause
  // that lasts to the end is kept, no motion follows it
  std::vector<int64_t> kept;
  for (size_t t = 0; t < length;) {
    if (!paused[t]) {
      kept.push_back(static_cast<int64_t>(t++));
      continue;
    }
    size_t end = t;  // one past the pause
    while (end < length && paused[end]) ++end;
    const bool left = end < length && hand_distance(std::min(length - 1, end - 1 + window), end - 1) > rule.radius_m;
    for (size_t s = t; s < end; ++s) {
      if (!left) kept.push_back(static_cast<int64_t>(s));
    }
    t = end;
  }
  return kept;
}

std::vector<int64_t> TargetSteps(const std::vector<int64_t>& kept, int64_t t, int64_t chunk) {
  std::vector<int64_t> out;
  if (kept.empty()) return out;
  const auto first = std::lower_bound(kept.begin(), kept.end(), t);
  const int64_t p = first == kept.end() ? static_cast<int64_t>(kept.size()) - 1 : first - kept.begin();
  for (int64_t j = 0; j < chunk; ++j) out.push_back(kept[static_cast<size_t>(std::min<int64_t>(p + j, static_cast<int64_t>(kept.size()) - 1))]);
  return out;
}

}  // namespace demogen::policy_lcbc
