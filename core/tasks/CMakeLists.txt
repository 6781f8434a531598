# The task suite: task files as data (configs/tasks), their scenes, layouts, observations,
# success predicates and scripted experts, on any Simulator backend.
add_library(demogen_tasks SHARED
  src/expression.cc
  src/task_definition.cc
  src/task_suite.cc
  src/task_env.cc
  src/expert.cc
  src/knowledge.cc
  src/plan_derivation.cc
  src/recording_simulator.cc
  src/demo_judge.cc
  src/play_scene.cc)
add_library(demogen::tasks ALIAS demogen_tasks)
set_target_properties(demogen_tasks PROPERTIES
  OUTPUT_NAME demogen_tasks
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME tasks)
target_include_directories(demogen_tasks PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(demogen_tasks PUBLIC demogen::core)
# where TaskSuite::DefaultDirectory looks: the source tree first, then the install tree (the
# top-level CMakeLists installs configs/, tasks included)
target_compile_definitions(demogen_tasks PRIVATE
  DEMOGEN_TASKS_SOURCE_DIR="${PROJECT_SOURCE_DIR}/configs/tasks"
  DEMOGEN_TASKS_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/demogen/configs/tasks")
install(TARGETS demogen_tasks EXPORT demogenTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# the engine's own headers are not installed: a plugin includes only the SDK (sdk/include)

# expert-table: the per-task success table of the scripted experts on a simulator plugin
add_executable(expert-table tools/expert_table.cc)
target_link_libraries(expert-table PRIVATE demogen::tasks)
target_compile_definitions(expert-table PRIVATE DEMOGEN_PLUGIN_DIR="${DEMOGEN_PLUGIN_OUTPUT_DIR}")
