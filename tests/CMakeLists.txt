# The test suite: GoogleTest executables registered with CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

# demogen_add_test(<name> SOURCES <files...> [LINK <libs...>])
function(demogen_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gmock GTest::gtest_main ${ARG_LINK})
  target_compile_definitions(${name} PRIVATE
    DEMOGEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DEMOGEN_BINARY_DIR="${PROJECT_BINARY_DIR}"
    DEMOGEN_PLUGIN_DIR="${DEMOGEN_PLUGIN_OUTPUT_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
endfunction()

# the tests of the libtorch plugins, and those that run a whole pipeline with them (left out
# when DEMOGEN_WITH_TORCH is OFF)
set(_torch_test_dirs labeler_idm labeler_pose policy_bc policy_lcbc policy_rt1 experiment template)
file(GLOB _test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir IN LISTS _test_dirs)
  get_filename_component(_name ${_dir} NAME)
  if(NOT DEMOGEN_WITH_TORCH AND _name IN_LIST _torch_test_dirs)
    continue()
  endif()
  if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
