# The SDK: what a plugin author includes and links.
configure_file(cmake/version.h.in ${CMAKE_BINARY_DIR}/generated/demogen/version.h @ONLY)

add_library(demogen_sdk SHARED
  src/camera_model.cc
  src/config.cc
  src/interfaces.cc
  src/status.cc)
add_library(demogen::sdk ALIAS demogen_sdk)
set_target_properties(demogen_sdk PROPERTIES
  OUTPUT_NAME demogen_sdk
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME sdk
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(demogen_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(demogen_sdk PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(demogen_sdk PUBLIC cxx_std_20)
target_link_libraries(demogen_sdk PRIVATE $<BUILD_INTERFACE:demogen_toml>)

install(TARGETS demogen_sdk EXPORT demogenTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# toml_parse.h is the engine's own (the parse its TOML readers share), not the SDK's
install(DIRECTORY include/demogen DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN toml_parse.h EXCLUDE)
install(FILES ${CMAKE_BINARY_DIR}/generated/demogen/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/demogen)
