# The dataset layer: robomimic-layout HDF5 datasets written as demos are produced, a reader
# that validates and streams them, and mp4 videos for people to watch.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)

add_library(demogen_data SHARED
  src/camera_metadata.cc
  src/dataset_reader.cc
  src/dataset_writer.cc
  src/episode_source.cc
  src/frames_file.cc
  src/hdf5_util.cc
  src/label_metrics.cc
  src/video_writer.cc)
add_library(demogen::data ALIAS demogen_data)
set_target_properties(demogen_data PROPERTIES
  OUTPUT_NAME demogen_data
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME data)
target_include_directories(demogen_data PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(demogen_data SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(demogen_data PRIVATE ${HDF5_C_DEFINITIONS})
target_link_libraries(demogen_data
  PUBLIC demogen::core
  PRIVATE ${HDF5_C_LIBRARIES} ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
install(TARGETS demogen_data EXPORT demogenTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# the engine's own headers are not installed: a plugin includes only the SDK (sdk/include)
