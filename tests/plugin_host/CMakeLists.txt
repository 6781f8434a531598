# Plugin host tests and the fixture libraries they load.
set(_fixture_dir ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
function(fixture_plugin target)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEFINES" ${ARGN})
  demogen_add_plugin(${target} SOURCES ${ARG_SOURCES} NO_INSTALL)
  set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_fixture_dir})
  if(ARG_DEFINES)
    target_compile_definitions(${target} PRIVATE ${ARG_DEFINES})
  endif()
endfunction()

fixture_plugin(fixture-expanders SOURCES fixtures/expanders.cc)
# outside the fixture folder, so that folder has one fixture.echo
fixture_plugin(fixture-duplicate SOURCES fixtures/duplicate.cc)
set_target_properties(fixture-duplicate PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_fixture_dir}/duplicate)
fixture_plugin(fixture-valid SOURCES fixtures/handwritten.cc)
fixture_plugin(fixture-abi-major SOURCES fixtures/handwritten.cc DEFINES FIXTURE_ABI_MAJOR=2 FIXTURE_ABI_MINOR=0)
fixture_plugin(fixture-abi-minor SOURCES fixtures/handwritten.cc DEFINES FIXTURE_ABI_MINOR=7)
fixture_plugin(fixture-sdk-minor SOURCES fixtures/handwritten.cc DEFINES FIXTURE_SDK_VERSION="0.99.0")
fixture_plugin(fixture-sdk-major SOURCES fixtures/handwritten.cc DEFINES FIXTURE_SDK_VERSION="7.0.0")
fixture_plugin(fixture-kind-version SOURCES fixtures/handwritten.cc DEFINES FIXTURE_KIND_VERSION=99)
fixture_plugin(fixture-fingerprint SOURCES fixtures/handwritten.cc DEFINES FIXTURE_FOREIGN_TOOLCHAIN=1)
# the entry symbol exists under another name: the version script must export it too
fixture_plugin(fixture-no-entry SOURCES fixtures/handwritten.cc DEFINES FIXTURE_ENTRY_NAME=demogen_plugin_entry_v0)
add_library(fixture-not-a-plugin SHARED fixtures/not_a_plugin.cc)
set_target_properties(fixture-not-a-plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_fixture_dir})
set(_fixtures fixture-expanders fixture-duplicate fixture-valid fixture-abi-major fixture-abi-minor
  fixture-sdk-minor fixture-sdk-major fixture-kind-version fixture-fingerprint fixture-no-entry fixture-not-a-plugin)

demogen_add_test(plugin_host_test
  SOURCES registry_test.cc config_test.cc cli_test.cc
  LINK demogen::core demogen::jobs)
add_dependencies(plugin_host_test ${_fixtures} demogen demogen-plugin-check)
target_compile_definitions(plugin_host_test PRIVATE
  DEMOGEN_FIXTURE_DIR="${_fixture_dir}"
  DEMOGEN_CLI="$<TARGET_FILE:demogen>")

# the conformance kit, run on the fixture expander library as a plugin author would
demogen_add_plugin_conformance_test(TARGET fixture-expanders PLUGIN fixture.echo)
