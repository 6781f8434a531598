// labeler-pose: the hand's trajectory and the trajectory -> action model's features.
#include "hand_track.h"

#include <algorithm>
#include <cmath>

namespace demogen::labeler_pose {

HandTrack Lift(const std::vector<HandDetection>& detections, const CameraModel& camera) {
  HandTrack track;
  track.positions.reserve(detections.size());
  track.openness.reserve(detections.size());
  for (const HandDetection& d : detections) {
    track.positions.push_back(camera.Unproject(d.u, d.v, d.depth));
    track.openness.push_back(d.openness);
  }
  return track;
}

size_t FillHidden(std::vector<HandDetection>& detections, double min_confidence) {
  std::vector<size_t> seen;
  for (size_t i = 0; i < detections.size(); ++i) {
    if (detections[i].confidence >= min_confidence) seen.push_back(i);
  }
  if (seen.empty()) return detections.size();
  const size_t hidden = detections.size() - seen.size();
  auto blend = [](const HandDetection& a, const HandDetection& b, double w) {
    HandDetection out;
    out.u = a.u + w * (b.u - a.u);
    out.v = a.v + w * (b.v - a.v);
    out.depth = a.depth + w * (b.depth - a.depth);
    out.openness = a.openness + w * (b.openness - a.openness);
    out.confidence = 0;  // interpolated, not seen
    return out;
  };
  for (size_t i = 0; i < seen.front(); ++i) detections[i] = blend(detections[seen.front()], detections[seen.front()], 0);
  for (size_t i = seen.back() + 1; i < detections.size(); ++i) detections[i] = blend(detections[seen.back()], detections[seen.back()], 0);
  for (size_t k = 0; k + 1 < seen.size(); ++k) {
    const size_t a = seen[k], b = seen[k + 1];
    for (size_t i = a + 1; i < b; ++i) {
      detections[i] = blend(detections[a], detections[b], static_cast<double>(i - a) / static_cast<double>(b - a));
    }
  }
  return hidden;
}

HandTrack TrackOfStates(const std::vector<std::vector<double>>& states) {
  HandTrack track;
  for (const auto& s : states) {
    track.positions.push_back({s[0], s[1], s[2]});
    track.openness.push_back(s[3]);
  }
  return track;
}

HandTrack Mirrored(const HandTrack& track, double sx, double sy) {
  HandTrack out = track;
  for (Vec3& p : out.positions) p[0] *= sx, p[1] *= sy;
  return out;
}

HandTrack Smooth(const HandTrack& track, int half) {
  if (half <= 0 || track.size() == 0) return track;
  const int64_t n = static_cast<int64_t>(track.size());
  HandTrack out = track;
  // running sums over the clamped window
  for (int64_t t = 0; t < n; ++t) {
    Vec3 sum{0, 0, 0};
    double open = 0;
    for (int64_t k = t - half; k <= t + half; ++k) {
      const int64_t i = std::clamp<int64_t>(k, 0, n - 1);
      for (int a = 0; a < 3; ++a) sum[a] += track.positions[i][a];
      open += track.openness[i];
    }
    const double count = 2.0 * half + 1;
    out.positions[t] = {sum[0] / count, sum[1] / count, sum[2] / count};
    out.openness[t] = open / count;
  }
  return out;
}

HandTrack AddDetectionNoise(const HandTrack& track, const CameraModel& camera, double lateral_cm, double depth_cm,
                            std::mt19937_64& rng) {
  HandTrack out = track;
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Vec3& p : out.positions) {
    const double r = normal(rng) * lateral_cm / 100, u = normal(rng) * lateral_cm / 100;
    const double f = normal(rng) * depth_cm / 100;
    for (int a = 0; a < 3; ++a) p[a] += r * camera.right()[a] + u * camera.up()[a] + f * camera.forward()[a];
  }
  return out;
}

HandTrack AddSceneBias(const HandTrack& track, const CameraModel& camera, double drift_cm, double drift_frames,
                       double openness_sd, std::mt19937_64& rng) {
  HandTrack out = track;
  std::normal_distribution<double> normal(0.0, 1.0);
  const double rho = std::exp(-1.0 / drift_frames);
  const double step = std::sqrt(1.0 - rho * rho);
  double depth = normal(rng), open = normal(rng);  // started from the walks' stationary spread
  for (size_t t = 0; t < out.size(); ++t) {
    for (int a = 0; a < 3; ++a) out.positions[t][a] += depth * drift_cm / 100 * camera.forward()[a];
    out.openness[t] += open * openness_sd;
    depth = rho * depth + step * normal(rng);
    open = rho * open + step * normal(rng);
  }
  return out;
}

int64_t ResponseFeatureCount(const ResponseShape& shape) {
  return 4 * (2 * int64_t{shape.window} + 2) + 3 * int64_t{shape.history};
}

void ResponseFeatures(const HandTrack& track, const ResponseShape& shape, size_t t, float* out) {
  const int64_t n = static_cast<int64_t>(track.size());
  const Vec3& origin = track.positions[t];
  const int64_t frames = 2 * int64_t{shape.window} + 2;
  auto relative = [&](int64_t frame, float* at) {
    const int64_t i = std::clamp<int64_t>(frame, 0, n - 1);
    for (int a = 0; a < 3; ++a) at[a] = static_cast<float>((track.positions[i][a] - origin[a]) * 100.0);
    return i;
  };
  for (int64_t j = 0; j < frames; ++j) {
    const int64_t i = relative(static_cast<int64_t>(t) - shape.window + j, out + 3 * j);
    out[3 * frames + j] = static_cast<float>(track.openness[i]);
  }
  for (int64_t k = 1; k <= shape.history; ++k) {
    relative(static_cast<int64_t>(t) - shape.window - k * shape.history_stride, out + 4 * frames + 3 * (k - 1));
  }
}

std::vector<float> ResponseMirror(const ResponseShape& shape, float sx, float sy) {
  std::vector<float> sign(static_cast<size_t>(ResponseFeatureCount(shape)), 1.0f);
  const size_t frames = 2 * static_cast<size_t>(shape.window) + 2;
  auto set = [&](size_t at) { sign[at] = sx, sign[at + 1] = sy; };
  for (size_t j = 0; j < frames; ++j) set(3 * j);
  for (size_t k = 0; k < static_cast<size_t>(shape.history); ++k) set(4 * frames + 3 * k);
  return sign;
}

std::vector<Vec3> MocapOffsets(const HandTrack& truth, const HandTrack& seen, const std::vector<Action>& actions,
                               double max_cm) {
  std::vector<Vec3> offsets;
  offsets.reserve(actions.size());
  if (truth.size() == 0) return offsets;
  Vec3 mocap = truth.positions[0];
  for (size_t t = 0; t < actions.size() && t < seen.size(); ++t) {
    Vec3 offset{};
    for (int a = 0; a < 3; ++a) {
      mocap[a] += 0.01 * std::clamp(actions[t][a], -1.0, 1.0);
      offset[a] = std::clamp((mocap[a] - seen.positions[t][a]) * 100.0, -max_cm, max_cm);
    }
    offsets.push_back(offset);
  }
  return offsets;
}

std::vector<Vec3> ActionsTrackingMocap(const HandTrack& track, const std::vector<Vec3>& offsets_cm) {
  std::vector<Vec3> actions;
  actions.reserve(offsets_cm.size());
  if (track.size() == 0) return actions;
  Vec3 mocap = track.positions[0];
  for (size_t t = 0; t < offsets_cm.size() && t < track.size(); ++t) {
    Vec3 action{};
    for (int a = 0; a < 3; ++a) {
      const double wanted = track.positions[t][a] + offsets_cm[t][a] / 100.0;
      action[a] = std::clamp((wanted - mocap[a]) * 100.0, -1.0, 1.0);
      mocap[a] += action[a] / 100.0;
    }
    actions.push_back(action);
  }
  return actions;
}

}  // namespace demogen::labeler_pose
