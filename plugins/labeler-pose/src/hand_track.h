// labeler-pose: the hand's trajectory through a video and the features the trajectory -> action
// model reads from it. Torch-free, so it is tested on its own.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "demogen/camera_model.h"
#include "demogen/types.h"

namespace demogen::labeler_pose {

/// What the detector reports for one frame, in the pixels of the camera that rendered it.
struct HandDetection {
  double u = 0, v = 0;     // image position of the hand origin
  double depth = 0;        // metres along the camera's view direction
  double openness = 0;     // the gripper observation (obs[3])
  double confidence = 1;   // the heatmap's mass near the found position, in [0, 1]
};

/// Replaces the detections of frames below `min_confidence` by linear interpolation between
/// the nearest frames at or above it (the first and last such frame repeat toward the ends).
/// Returns the number of frames replaced; all of them when no frame reaches it (nothing is
/// changed then).
size_t FillHidden(std::vector<HandDetection>& detections, double min_confidence);

/// The hand through a video: per frame its origin (world, metres) and gripper openness.
struct HandTrack {
  std::vector<Vec3> positions;
  std::vector<double> openness;
  size_t size() const { return positions.size(); }
};

/// Lifts detections to the world through `camera` (the camera of the frames they were found in).
HandTrack Lift(const std::vector<HandDetection>& detections, const CameraModel& camera);

/// The track of a labelled episode's states: obs[0:3] is the hand, obs[3] the openness.
HandTrack TrackOfStates(const std::vector<std::vector<double>>& states);

/// The track mirrored: x positions times `sx`, y positions times `sy` (each +1 or -1).
HandTrack Mirrored(const HandTrack& track, double sx, double sy);

/// The moving average over frames t - half ... t + half (the ends repeat the first and last
/// frame) of positions and openness; half = 0 returns the track as it is.
HandTrack Smooth(const HandTrack& track, int half);

/// Adds the noise the detector makes to a true track: per frame, Gaussian noise of `lateral_cm`
/// across `camera`'s view and `depth_cm` along it.
HandTrack AddDetectionNoise(const HandTrack& track, const CameraModel& camera, double lateral_cm, double depth_cm,
                            std::mt19937_64& rng);

/// Adds the slow errors a detector makes in a scene it never trained on: along `camera`'s view a
/// drift of stationary standard deviation `drift_cm`, and on the gripper openness one of
/// `openness_sd`; each a first-order autoregressive walk whose correlation falls to 1/e over
/// `drift_frames` frames, started from its stationary spread.
HandTrack AddSceneBias(const HandTrack& track, const CameraModel& camera, double drift_cm, double drift_frames,
                       double openness_sd, std::mt19937_64& rng);

/// The shape of the trajectory -> action model's input: frames t - window ... t + window + 1
/// around transition t and, with `history` > 0, that many earlier frames `history_stride` apart
/// before the window (how the hand came to where it is: a hand that stopped short after moving
/// fast was blocked and may still be pushed, one that slowed down was brought to rest).
struct ResponseShape {
  int window = 6;
  int history = 0;
  int history_stride = 5;
};

/// Features per transition for a shape.
int64_t ResponseFeatureCount(const ResponseShape& shape);

/// The features of transition t (frame t to t + 1) into `out` (ResponseFeatureCount floats):
/// the positions of frames t - window ... t + window + 1 (clamped to the track) relative to frame
/// t, in centimetres, then their openness, then the positions of the history frames
/// t - window - k * history_stride (k = 1 ... history, clamped) relative to frame t.
void ResponseFeatures(const HandTrack& track, const ResponseShape& shape, size_t t, float* out);

/// The sign of each feature under the mirror x -> sx x, y -> sy y (ResponseFeatureCount floats).
std::vector<float> ResponseMirror(const ResponseShape& shape, float sx, float sy);

/// Where the mocap target stands after each action relative to the hand before it, in
/// centimetres: the mocap starts at `truth`'s first frame and moves 1 cm per unit of each action
/// (clamped to [-1, 1]), as the engine's tasks move it; the lead is taken on `seen` (the true
/// track itself, or the track as the labeler reads it, noised and smoothed: then `seen` plus the
/// lead is the true mocap, the reading error included) and clamped to [-max_cm, max_cm] per axis
/// (a hand held against a part lets the mocap run far ahead, which the video cannot show; beyond
/// max_cm it reads as "pushing"). One offset per action, as far as `seen` has frames.
std::vector<Vec3> MocapOffsets(const HandTrack& truth, const HandTrack& seen, const std::vector<Action>& actions,
                               double max_cm);

/// The actions that move a mocap, started at the first frame's hand, to hand(t) + offsets[t]
/// after each action t, each axis clamped to [-1, 1]: the mocap follows the tracked hand, so an
/// error in one offset moves one action and never adds up along the video. One action
/// (x, y, z) per offset; the track needs at least as many frames as there are offsets.
std::vector<Vec3> ActionsTrackingMocap(const HandTrack& track, const std::vector<Vec3>& offsets_cm);

}  // namespace demogen::labeler_pose
