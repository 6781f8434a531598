cmake_minimum_required(VERSION 3.25)
project(demogen VERSION 0.4.0 DESCRIPTION "Teach a robot a novel skill from one sentence" LANGUAGES C CXX)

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
# OFF leaves out the plugins built on libtorch (labeler-idm, labeler-pose, the policies) and the
# tests that need them: the sanitizer presets' quick trees (libtorch headers are most of a
# build's time)
option(DEMOGEN_WITH_TORCH "Build the libtorch plugins and their tests" ON)
set(DEMOGEN_TORCH_PLUGINS labeler-idm labeler-pose policy-bc policy-common policy-lcbc policy-rt1)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # paths relative to the checkout, so a fresh clone elsewhere still hits the cache
  set(_ccache ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1 ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${_ccache})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${_ccache})
endif()

include(GNUInstallDirs)
# installed libraries find each other next to themselves
set(CMAKE_INSTALL_RPATH "$ORIGIN")
set(DEMOGEN_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/demogen/plugins)
# the build tree mirrors the install layout (bin/, lib/demogen/plugins/), so the CLI finds
# its plugins the same way in both
set(DEMOGEN_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/${DEMOGEN_PLUGIN_INSTALL_DIR})
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(Boost 1.74 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
# toml++ header-only and without exceptions, the same way in every target that includes it
# (Debian's shared build has only the exception-mode symbols)
add_library(demogen_toml INTERFACE)
target_compile_definitions(demogen_toml INTERFACE TOML_HEADER_ONLY=1 TOML_EXCEPTIONS=0)
get_target_property(_toml_includes tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(demogen_toml SYSTEM INTERFACE ${_toml_includes})
install(TARGETS demogen_toml EXPORT demogenTargets)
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
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/demogen/configs)
install(DIRECTORY sdk/templates/ DESTINATION ${CMAKE_INSTALL_DATADIR}/demogen/templates)
install(FILES docs/sdk.md docs/datasets.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(EXPORT demogenTargets NAMESPACE demogen:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demogen)
