# policy-common: small pieces the policy plugins (and labeler-idm, for the allocator) share, as a static library (PIC) each plugin
# links into itself: instruction tokenisation and vocabulary, frame resizing to a network's
# input, libtorch/OpenBLAS threads set once per process, the binned-action loss/decoding, the
# optimiser and the training loop (steps, reports, validation, early stopping, chunks of
# episodes), the image policies' plan of which episodes to read, and the JSON header of a
# checkpoint directory.
# Plugins still know only the SDK; this library is part of the plugins' room, not the host's.
find_package(Torch REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)

add_library(policy_common STATIC src/vocabulary.cc src/frames.cc src/torch_common.cc src/training_loop.cc src/episode_plan.cc
  src/checkpoint_file.cc)
set_target_properties(policy_common PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(policy_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(policy_common SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(policy_common PUBLIC demogen::sdk torch nlohmann_json::nlohmann_json PRIVATE opencv_core opencv_imgproc ${CMAKE_DL_LIBS})
