# labeler-idm: the paper's inverse dynamics model (libtorch, OpenCV). Canny edge maps of the
# frames, a per-frame CNN, a transformer encoder over a sliding window; actions as bins or
# continuous values, and the low-dimensional state of every frame. torch headers stay in
# idm_model.cc, idm_labeler.cc (and the benchmark).
find_package(Torch REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
demogen_add_plugin(labeler-idm
  SOURCES
    src/edge_preprocess.cc
    src/idm_checkpoint.cc
    src/idm_labeler.cc
    src/idm_metrics.cc
    src/idm_model.cc
  LINK ${TORCH_LIBRARIES} opencv_core opencv_imgproc nlohmann_json::nlohmann_json policy_common)
target_include_directories(labeler-idm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(labeler-idm SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# training samples/s of the same network in C++ libtorch and in Python PyTorch, in one run; the
# benchmark compiles the plugin's network (idm_model.cc, idm_checkpoint.cc) into itself
if(DEMOGEN_BUILD_BENCHMARKS)
  add_executable(bench-labeler-idm bench/idm_bench.cc src/idm_model.cc src/idm_checkpoint.cc)
  target_include_directories(bench-labeler-idm PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(bench-labeler-idm PRIVATE demogen::sdk ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
  target_compile_definitions(bench-labeler-idm PRIVATE
    DEMOGEN_IDM_BENCH_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/bench/idm_bench.py")
endif()
