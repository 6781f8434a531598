# labeler-idm: the paper's inverse dynamics model (libtorch, OpenCV). Canny edge maps of the
# frames, a per-frame CNN, a transformer encoder over a sliding window; actions as bins or
# continuous values, and the low-dimensional state of every frame. torch headers stay in
# idm_model.cc and idm_labeler.cc.
find_package(Torch REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
demogen_add_plugin(labeler-idm
  SOURCES
    src/edge_preprocess.cc
    src/idm_checkpoint.cc
    src/idm_labeler.cc
    src/idm_metrics.cc
    src/idm_model.cc
  LINK ${TORCH_LIBRARIES} opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
target_include_directories(labeler-idm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(labeler-idm SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
