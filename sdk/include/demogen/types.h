// demogen/types.h: value types exchanged between the host and plugins of every kind.
//
// Only std types appear here, so a plugin built against this SDK with the same toolchain can
// exchange them with the host (the toolchain fingerprint in the plugin descriptor checks it).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace demogen {
inline namespace v1 {

/// A point or direction in metres, world frame unless stated.
using Vec3 = std::array<double, 3>;
/// A unit quaternion, (w, x, y, z).
using Quat = std::array<double, 4>;

/// True when every component is finite (no NaN, no infinity).
template <typename T, size_t N>
bool IsFinite(const std::array<T, N>& v) {
  for (T x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

/// A rigid transform.
struct Pose {
  Vec3 pos{0, 0, 0};
  Quat quat{1, 0, 0, 0};
};

/// An 8-bit image, rows top-first, channels interleaved (RGB when channels == 3).
struct Image {
  int width = 0;
  int height = 0;
  int channels = 3;
  std::vector<uint8_t> pixels;  // width * height * channels

  bool empty() const { return pixels.empty(); }
  uint8_t at(int x, int y, int c = 0) const {
    return pixels[(static_cast<size_t>(y) * width + x) * channels + c];
  }
};

/// A free ("orbit") camera in MuJoCo's convention. The defaults are the paper authors' data
/// camera (their test_camera.py: distance 1.25, azimuth 145, elevation -25, lookat (0, 0.65, 0));
/// they render 512 x 512.
struct Camera {
  Vec3 lookat{0, 0.65, 0};
  double distance = 1.25;
  double azimuth = 145;    // degrees
  double elevation = -25;  // degrees
  double fovy = 45;        // degrees
  int width = 128;
  int height = 128;
  bool high_quality = false;  // shadows, multisampling
};

/// A sequence of frames at a fixed rate.
struct Video {
  double fps = 0;
  std::vector<Image> frames;
  /// The camera that rendered the frames, when it is known (a dataset's or generator's
  /// metadata): a labeler that lifts image points to 3-D needs it.
  std::optional<Camera> camera;
};

/// What a task is called and how it is described to a learner.
struct TaskInfo {
  std::string name;         // "door-open"
  std::string group;        // "door"
  std::string instruction;  // the sentence a policy is conditioned on
};

/// An action: [dx, dy, dz, grip] in [-1, 1] for the MetaWorld robot.
using Action = std::vector<double>;

/// What a policy sees at one step.
struct Observation {
  std::vector<double> state;           // the 39-D MetaWorld vector
  std::map<std::string, Image> images;  // camera name -> frame, when requested
};

/// One recorded episode. Aligned arrays: states[t] is observed before actions[t] is taken.
struct Episode {
  TaskInfo task;
  uint64_t seed = 0;
  std::string provenance;  // "expert", "generated+labeler-idm", ...
  std::vector<std::vector<double>> states;
  std::vector<Action> actions;
  std::vector<double> rewards;
  std::vector<uint8_t> successes;  // the task's success predicate after each action
  Video video;                     // frames aligned with states (may be empty)
};

/// The expander's reading of an instruction (the paper's Table 1).
struct ExpandedPrompt {
  std::string instruction;            // the sentence as given
  std::string text;                   // the emphasised prompt, "..., (Close), (Lock)"
  std::vector<std::string> objects;   // key objects ("door")
  std::vector<std::string> actions;   // key actions ("close", "lock")
  std::vector<std::string> context;   // context words ("wall", "topdown")
  std::string task;                   // the known task the sentence was matched to ("" = none)
};

/// One primitive of a motion plan for the gripper. The target of a step is a point of a
/// scene entity plus an offset; the gripper is held at `gripper` while the step runs.
struct PlanStep {
  std::string primitive;  // "move", "descend", "grip", "release", "push", "pull", ...
  std::string entity;     // scene entity the target is relative to ("" = absolute)
  Vec3 offset{0, 0, 0};   // target = entity point + offset (metres)
  double gripper = -1;    // -1 open ... +1 closed
  double gain = 10;       // action = gain * (target - hand), clipped to [-1, 1]
  double tolerance = 0.02;  // the step ends when the hand is this close to the target
  int max_steps = 100;      // or after this many control steps
  std::string purpose;      // why the step is there ("clear the wall"); executors ignore it
};

/// A motion plan: what a vision-language model would script for the arm.
struct MotionPlan {
  std::string task;                // the task the plan was made for (may be a new one)
  std::vector<PlanStep> steps;
  std::string rationale;           // how it was derived, for people
};

}  // namespace v1
}  // namespace demogen
