# The jobs `demogen run` performs: scripted experts, data collection, demo generation, ...
add_library(demogen_jobs SHARED
  src/builtin.cc
  src/camera_settings.cc
  src/child_process.cc
  src/collect_job.cc
  src/eval_job.cc
  src/experiment_job.cc
  src/experiment_report.cc
  src/experts_job.cc
  src/generate_job.cc
  src/label_job.cc
  src/sweep.cc
  src/train_job.cc
  src/validate_job.cc
  src/trained_plugin.cc)
add_library(demogen::jobs ALIAS demogen_jobs)
set_target_properties(demogen_jobs PROPERTIES OUTPUT_NAME demogen_jobs EXPORT_NAME jobs
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(demogen_jobs PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
target_include_directories(demogen_jobs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(demogen_jobs PUBLIC demogen::core PRIVATE demogen::tasks demogen::data nlohmann_json::nlohmann_json
  ${OpenCV_LIBS})
install(TARGETS demogen_jobs EXPORT demogenTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# the engine's own headers are not installed: a plugin includes only the SDK (sdk/include)
