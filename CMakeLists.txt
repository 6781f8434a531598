cmake_minimum_required(VERSION 3.25)
project(demogen VERSION 0.1.0 DESCRIPTION "Teach a robot a novel skill from one sentence" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(DEMOGEN_BUILD_TESTS "Build the test suite" ON)
option(DEMOGEN_BUILD_BENCHMARKS "Build the benchmarks" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(GNUInstallDirs)
set(DEMOGEN_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/demogen/plugins)
# plugins of this build land in one folder, so the CLI finds them from the build tree
set(DEMOGEN_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/plugins)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(Boost 1.74 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)

add_subdirectory(sdk)
include(sdk/cmake/DemogenPlugin.cmake)
add_subdirectory(core)
add_subdirectory(plugins)
add_subdirectory(tools)

if(DEMOGEN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(sdk/testkit)
  add_subdirectory(tests)
endif()

# the installed CMake package: find_package(demogen) gives demogen::sdk, demogen::core,
# demogen::testkit and the functions demogen_add_plugin / demogen_add_plugin_conformance_test
include(CMakePackageConfigHelpers)
configure_package_config_file(sdk/cmake/demogenConfig.cmake.in
  ${CMAKE_BINARY_DIR}/demogenConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demogen)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/demogenConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/demogenConfig.cmake ${CMAKE_BINARY_DIR}/demogenConfigVersion.cmake
  sdk/cmake/DemogenPlugin.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demogen)
install(EXPORT demogenTargets NAMESPACE demogen:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demogen)
