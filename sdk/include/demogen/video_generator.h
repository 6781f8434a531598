// demogen/video_generator.h: the VideoGenerator kind, the paper's demonstration video model.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "demogen/export.h"
#include "demogen/scene.h"
#include "demogen/simulator.h"
#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen {
inline namespace v1 {

/// What to generate.
struct GenerateRequest {
  ExpandedPrompt prompt;
  MotionPlan plan;
  Scene scene;
  Layout layout;             // the initial scene of this demo
  uint64_t seed = 0;
  Camera camera;             // view and size of the frames
  int max_frames = 36;       // frames handed to the labeler
  int frame_skip = 3;        // sample every n-th control step
  Simulator* simulator = nullptr;  // a built simulator for physics-grounded generators, else null
};

/// A generated demonstration. Frames only: actions are the labeler's job.
struct GeneratedDemo {
  Video video;        // the demonstration
  Video pose_video;   // the gripper alone (pose conditioning), may be empty
  std::string metadata_json;  // generator-specific details, JSON object text
};

/// Turns a prompt and plan into a demonstration video.
///
/// Contract (what the host relies on; the conformance kit checks what it can):
/// - States: created from its config, then any number of Generate calls; each call stands
///   alone (the demo of seed s is the same whatever was generated before it).
/// - Errors are returned, never thrown (the host catches an escaping exception and reports it
///   as INTERNAL naming the plugin and the method, but that is a bug). INVALID_ARGUMENT for
///   input wrong in itself (the CLI exits 2: bad usage), FAILED_PRECONDITION for a call the
///   object's state does not allow (also exit 2), anything else exits 1 (a failure while
///   running). Every message names what was wrong and, where there is one, the fix.
/// - Frames: every frame of `video` is request.camera.width x height RGB, and video.camera
///   is the camera they were made with (a labeler lifts pixels to 3-D with it). `video` has
///   at least 2 frames (one transition). Frames only: the demo carries no actions; the
///   labeler recovers them.
/// - Determinism: the same request (seed included) gives the same frames.
/// - Metadata: `metadata_json` is a JSON object of the generator's own details (what it did,
///   plan steps reached). Ground truth about what was executed (actions, the true hand) goes
///   only under keys starting "oracle_" and only when the user asked for it: the label job
///   gives such keys to ORACLE labelers alone.
/// - Zero-shot: a plan for a task no example demonstrated is generated like any other; the
///   generator never judges success (the host does, with the task's predicate, and reports it).
/// - request.simulator is a built simulator the host owns, at the demo's layout after
///   Reset, for a physics-grounded generator; it is used from the calling thread only.
class DEMOGEN_API VideoGenerator {
 public:
  static constexpr std::string_view kKind = "video_generator";
  static constexpr uint32_t kApiVersion = 2;  // 2: Video carries its camera

  VideoGenerator(const VideoGenerator&) = delete;
  VideoGenerator& operator=(const VideoGenerator&) = delete;
  virtual ~VideoGenerator();

  /// One demonstration for `request`. INVALID_ARGUMENT for a request it cannot render (a plan
  /// step it does not know, a camera size it cannot make, no request.simulator for a
  /// generator that needs one).
  virtual Expected<GeneratedDemo> Generate(const GenerateRequest& request) = 0;

 protected:
  VideoGenerator() = default;
};

}  // namespace v1
}  // namespace demogen
