# labeler-pose and labeler-pose-oracle: training on synthetic videos of a hand seen through a
# camera model, labelling, checkpoints and refusals through the real host; the trajectory
# pieces directly; the conformance kit on both.
if(TARGET labeler-pose)
  set(_pose_src ${PROJECT_SOURCE_DIR}/plugins/labeler-pose/src)
  demogen_add_test(labeler_pose_test
    SOURCES labeler_pose_test.cc ${_pose_src}/hand_track.cc
    LINK demogen::core demogen::sdk nlohmann_json::nlohmann_json)
  target_include_directories(labeler_pose_test PRIVATE ${_pose_src})
  add_dependencies(labeler_pose_test labeler-pose)
  if(TARGET demogen::plugin-check)
    demogen_add_plugin_conformance_test(TARGET labeler-pose PLUGIN labeler-pose
      CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/conformance.toml TIMEOUT 300)
    demogen_add_plugin_conformance_test(TARGET labeler-pose PLUGIN labeler-pose-oracle
      CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/conformance.toml TIMEOUT 300)
  endif()
endif()
