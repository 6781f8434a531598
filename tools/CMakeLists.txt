# Command-line tools.
add_executable(demogen demogen/main.cc)
target_link_libraries(demogen PRIVATE demogen::core demogen::jobs CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(demogen PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS demogen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# benchmarks (figures next to their anchors, measured in one run)
if(DEMOGEN_BUILD_BENCHMARKS AND TARGET demogen_mujoco_scene)
  add_executable(bench-simulators bench/bench_simulators.cc)
  target_link_libraries(bench-simulators PRIVATE demogen::core demogen::tasks demogen_mujoco_scene)
endif()
if(DEMOGEN_BUILD_BENCHMARKS)
  add_executable(bench-labelers bench/bench_labelers.cc)
  target_link_libraries(bench-labelers PRIVATE demogen::core demogen::tasks)
  add_executable(bench-generation bench/bench_generation.cc)
  target_link_libraries(bench-generation PRIVATE demogen::core demogen::tasks)
  target_compile_definitions(bench-generation PRIVATE DEMOGEN_PLUGIN_DIR="${DEMOGEN_PLUGIN_OUTPUT_DIR}")
endif()

# generation-table: how many planned, generated demos of each task accomplish it
add_executable(generation-table generation_table/generation_table.cc)
target_link_libraries(generation-table PRIVATE demogen::core demogen::tasks)
target_compile_definitions(generation-table PRIVATE DEMOGEN_PLUGIN_DIR="${DEMOGEN_PLUGIN_OUTPUT_DIR}")

# idm-table: a trained dynamics labeler's action accuracy on held-out and zero-shot expert demos
add_executable(idm-table idm_table/idm_table.cc)
target_link_libraries(idm-table PRIVATE demogen::core demogen::jobs demogen::data demogen::tasks nlohmann_json::nlohmann_json)
target_compile_definitions(idm-table PRIVATE DEMOGEN_PLUGIN_DIR="${DEMOGEN_PLUGIN_OUTPUT_DIR}")

# step-response: how the hand follows the mocap on each backend and on MetaWorld's Sawyer arm
if(TARGET demogen_mujoco_scene)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  add_executable(step-response step_response/step_response.cc)
  target_include_directories(step-response SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(step-response PRIVATE demogen::core demogen::tasks demogen_mujoco_scene opencv_core opencv_imgproc opencv_imgcodecs)
endif()
