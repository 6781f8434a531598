# labeler-pose: a DynamicsLabeler that finds the hand (a fully convolutional heatmap detector
# with depth and gripper openness, libtorch), lifts it to 3-D with the video's camera and turns
# the trajectory into actions with a learned response model; and labeler-pose-oracle, the same
# response model on the generator's true hand trajectory (an ablation). torch headers stay in
# pose_nets.cc and pose_labeler.cc.
find_package(Torch REQUIRED)
demogen_add_plugin(labeler-pose
  SOURCES
    src/hand_track.cc
    src/pose_labeler.cc
    src/pose_nets.cc
  LINK ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json policy_common)
target_include_directories(labeler-pose PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
