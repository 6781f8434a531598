# The host: plugin registry, configuration, run directories, task suite, pipeline stages.
add_library(demogen_core SHARED
  src/config_file.cc
  src/host.cc
  src/job.cc
  src/logging.cc
  src/paths.cc
  src/plugin_registry.cc
  src/progress.cc
  src/training_monitor.cc
  src/run_config.cc
  src/run_dir.cc
  src/schema.cc
  src/text.cc)
add_library(demogen::core ALIAS demogen_core)
set_target_properties(demogen_core PROPERTIES
  OUTPUT_NAME demogen_core
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME core)
target_include_directories(demogen_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(demogen_core PRIVATE ${PROJECT_SOURCE_DIR}/sdk/src)
target_link_libraries(demogen_core
  PUBLIC demogen::sdk demogen_toml
  PRIVATE Boost::headers spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_definitions(demogen_core PRIVATE DEMOGEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS demogen_core EXPORT demogenTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# the engine's own headers are not installed: a plugin includes only the SDK (sdk/include)

# the task suite (scenes, randomisation, observations, success, scripted experts)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tasks/CMakeLists.txt)
  add_subdirectory(tasks)
endif()
# the dataset layer (robomimic HDF5, mp4 videos)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/data/CMakeLists.txt)
  add_subdirectory(data)
endif()

# the jobs (built on the task suite and the dataset layer)
add_subdirectory(jobs)
