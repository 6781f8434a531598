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
class DEMOGEN_API VideoGenerator {
 public:
  static constexpr std::string_view kKind = "video_generator";
  static constexpr uint32_t kApiVersion = 2;  // 2: Video carries its camera

  VideoGenerator(const VideoGenerator&) = delete;
  VideoGenerator& operator=(const VideoGenerator&) = delete;
  virtual ~VideoGenerator();

  virtual Expected<GeneratedDemo> Generate(const GenerateRequest& request) = 0;

 protected:
  VideoGenerator() = default;
};

}  // namespace v1
}  // namespace demogen
