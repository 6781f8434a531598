// demogen/core/data/dataset_layout.h: names of the groups, datasets and attributes of a
// DemoGen dataset (robomimic's HDF5 layout plus a few DemoGen attributes).
//
// The full layout is described in docs/datasets.md.
#pragma once

#include <string>
#include <string_view>

namespace demogen::core::data {

/// Group and dataset names.
inline constexpr std::string_view kDataGroup = "data";
inline constexpr std::string_view kMaskGroup = "mask";
inline constexpr std::string_view kDemoPrefix = "demo_";
inline constexpr std::string_view kActions = "actions";
inline constexpr std::string_view kStates = "states";
inline constexpr std::string_view kRewards = "rewards";
inline constexpr std::string_view kDones = "dones";
inline constexpr std::string_view kSuccesses = "successes";  // DemoGen: success predicate per step
inline constexpr std::string_view kObsGroup = "obs";
inline constexpr std::string_view kNextObsGroup = "next_obs";
inline constexpr std::string_view kStateKey = "state";      // obs/state, next_obs/state
inline constexpr std::string_view kImageSuffix = "_image";  // obs/<camera>_image

/// A frames file (FramesWriter): data/demo_N/{frames, pose_frames, sampled_frames}, no actions.
inline constexpr std::string_view kFrames = "frames";
inline constexpr std::string_view kPoseFrames = "pose_frames";
inline constexpr std::string_view kSampledFrames = "sampled_frames";

/// Attribute names.
inline constexpr std::string_view kAttrTotal = "total";
inline constexpr std::string_view kAttrEnvArgs = "env_args";
inline constexpr std::string_view kAttrFps = "fps";
inline constexpr std::string_view kAttrNumSamples = "num_samples";
inline constexpr std::string_view kAttrInstruction = "instruction";
inline constexpr std::string_view kAttrTask = "task";
inline constexpr std::string_view kAttrTaskGroup = "task_group";
inline constexpr std::string_view kAttrSeed = "seed";
inline constexpr std::string_view kAttrProvenance = "provenance";
inline constexpr std::string_view kAttrSuccess = "success";
inline constexpr std::string_view kAttrDemogenVersion = "demogen_version";
inline constexpr std::string_view kAttrCreated = "created";
inline constexpr std::string_view kAttrComplete = "complete";
inline constexpr std::string_view kAttrContent = "content";        // root of a frames file: "frames"
inline constexpr std::string_view kAttrNumFrames = "num_frames";   // a frames file's demo
inline constexpr std::string_view kAttrLabelledStates = "labelled_states";  // "none": obs/state is a placeholder
inline constexpr std::string_view kContentFrames = "frames";

/// robomimic's EnvType values (robomimic/envs/env_base.py).
inline constexpr int kEnvTypeRobosuite = 1;
inline constexpr int kEnvTypeGym = 2;
inline constexpr int kEnvTypeIgMomart = 3;

/// "demo_<index>".
inline std::string DemoName(int index) { return std::string(kDemoPrefix) + std::to_string(index); }

/// "<camera>_image", the obs key of a camera's frames.
inline std::string ImageKey(std::string_view camera) {
  return std::string(camera) + std::string(kImageSuffix);
}

}  // namespace demogen::core::data
