# simulator-mujoco: the MuJoCo 2.2.2 backend of the Simulator kind.
#
# Two targets:
#   demogen_mujoco_scene     a small static library (PIC): Scene -> MJCF, MJCF loading from
#                            memory, and the offscreen renderer (OSMesa or EGL, chosen at run
#                            time). Other backends link it to draw their scenes the same way.
#   simulator-mujoco         the plugin library.
find_package(mujoco 2.2 REQUIRED)

add_library(demogen_mujoco_scene STATIC
  src/gl_context.cc
  src/mjcf_builder.cc
  src/offscreen_renderer.cc
  src/state.cc)
add_library(demogen::mujoco_scene ALIAS demogen_mujoco_scene)
set_target_properties(demogen_mujoco_scene PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(demogen_mujoco_scene
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# GL libraries are opened at run time (dlopen), never linked: which one MuJoCo's loader
# binds to is decided by what is loaded into the process, see src/gl_context.h
target_link_libraries(demogen_mujoco_scene
  PUBLIC demogen::sdk mujoco::mujoco
  PRIVATE ${CMAKE_DL_LIBS})

demogen_add_plugin(simulator-mujoco
  SOURCES src/mujoco_simulator.cc
  LINK demogen_mujoco_scene mujoco::mujoco)
target_include_directories(simulator-mujoco PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

# env-steps/s and frames/s against raw mj_step on the same MJCF, in one run
find_package(benchmark QUIET)
if(DEMOGEN_BUILD_BENCHMARKS AND benchmark_FOUND AND TARGET demogen::core)
  add_executable(bench-simulator-mujoco bench/mujoco_bench.cc)
  target_link_libraries(bench-simulator-mujoco PRIVATE
    demogen_mujoco_scene demogen::core benchmark::benchmark)
  target_compile_definitions(bench-simulator-mujoco PRIVATE
    DEMOGEN_PLUGIN_DIR="${DEMOGEN_PLUGIN_OUTPUT_DIR}")
  add_dependencies(bench-simulator-mujoco simulator-mujoco)
endif()
