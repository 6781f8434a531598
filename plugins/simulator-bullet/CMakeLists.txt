# simulator-bullet: the Bullet 3 backend of the Simulator kind (double-precision Bullet).
#
# Physics runs on Debian's libbullet-dev (the -float64 libraries). Frames are drawn by the
# MuJoCo backend's renderer library (demogen_mujoco_scene) on a kinematic copy of the scene,
# so both backends draw identical frames for identical poses.
find_package(Bullet REQUIRED CONFIGS BulletConfig-float64.cmake)

# Bullet's config file gives paths relative to its root
set(_bullet_include ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
set(_bullet_libs)
foreach(_lib IN ITEMS LinearMath-float64 BulletCollision-float64 BulletDynamics-float64)
  find_library(_path_${_lib} NAMES ${_lib} PATHS ${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS} NO_DEFAULT_PATH)
  if(NOT _path_${_lib})
    message(FATAL_ERROR "simulator-bullet: lib${_lib}.so not found; install libbullet-dev")
  endif()
  list(APPEND _bullet_libs ${_path_${_lib}})
endforeach()

# the renderer library of the MuJoCo backend (a sibling plugin folder, defined later in the
# same build: the name resolves when the build is generated)
if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../simulator-mujoco/CMakeLists.txt)
  message(FATAL_ERROR "simulator-bullet renders through plugins/simulator-mujoco's demogen_mujoco_scene")
endif()

add_library(demogen_bullet_physics STATIC
  src/bullet_simulator.cc
  src/scene_renderer.cc)
set_target_properties(demogen_bullet_physics PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(demogen_bullet_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${_bullet_include})
target_compile_definitions(demogen_bullet_physics PUBLIC BT_USE_DOUBLE_PRECISION)
target_link_libraries(demogen_bullet_physics PUBLIC demogen::sdk ${_bullet_libs} PRIVATE demogen_mujoco_scene)

demogen_add_plugin(simulator-bullet
  SOURCES src/plugin.cc
  LINK demogen_bullet_physics)

# env-steps/s of a representative scene, printed beside the numbers it stands against
if(DEMOGEN_BUILD_BENCHMARKS)
  add_executable(bench-simulator-bullet bench/bullet_bench.cc)
  target_link_libraries(bench-simulator-bullet PRIVATE demogen_bullet_physics)
endif()
