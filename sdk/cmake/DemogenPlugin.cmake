# DemogenPlugin.cmake: build, install and test DemoGen plugins (in the engine's tree or out
# of it, after find_package(demogen)).
#
#   demogen_add_plugin(<target> SOURCES <files...> [LINK <libs...>] [NO_INSTALL])
#     A MODULE library lib<target>.so linked against demogen::sdk, with hidden visibility and a
#     version script that exports only the plugin entry symbol; installed to
#     <prefix>/lib/demogen/plugins unless NO_INSTALL. It is built with the host's C++
#     standard (no extensions), a setting the host's toolchain fingerprint checks, so a
#     default build is not refused for it; a compiler other than the
#     host's is warned about at configure time (the host refuses it at load).
#
#   demogen_add_plugin_conformance_test(TARGET <target> PLUGIN <name> [CONFIG <file.toml>]
#                                       [LABELS <labels...>] [TIMEOUT <seconds>])
#     Registers a CTest test that runs the SDK's conformance kit on the built library.
include_guard(GLOBAL)

set(_DEMOGEN_PLUGIN_CMAKE_DIR ${CMAKE_CURRENT_LIST_DIR})

function(demogen_add_plugin target)
  cmake_parse_arguments(ARG "NO_INSTALL" "" "SOURCES;LINK" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "demogen_add_plugin(${target}): SOURCES is required")
  endif()
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE demogen::sdk ${ARG_LINK})
  set(_script ${CMAKE_CURRENT_BINARY_DIR}/${target}.exports.map)
  file(WRITE ${_script} "{\n  global: demogen_plugin_entry_v1;\n  local: *;\n};\n")
  if(NOT DEFINED DEMOGEN_HOST_CXX_STANDARD)  # in the engine's own tree
    set(DEMOGEN_HOST_CXX_STANDARD ${CMAKE_CXX_STANDARD})
    set(DEMOGEN_HOST_CXX_COMPILER_ID ${CMAKE_CXX_COMPILER_ID})
  endif()
  if(DEMOGEN_HOST_CXX_COMPILER_ID AND NOT CMAKE_CXX_COMPILER_ID STREQUAL DEMOGEN_HOST_CXX_COMPILER_ID)
    message(WARNING "demogen_add_plugin(${target}): the engine was built with ${DEMOGEN_HOST_CXX_COMPILER_ID} and "
                    "this plugin with ${CMAKE_CXX_COMPILER_ID}; the engine refuses a plugin of another toolchain. "
                    "Configure with -DCMAKE_CXX_COMPILER=<the ${DEMOGEN_HOST_CXX_COMPILER_ID} compiler>.")
  endif()
  set_target_properties(${target} PROPERTIES
    CXX_STANDARD ${DEMOGEN_HOST_CXX_STANDARD}
    CXX_STANDARD_REQUIRED ON
    CXX_EXTENSIONS OFF
    CXX_VISIBILITY_PRESET hidden
    C_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    PREFIX "lib"
    BUILD_RPATH_USE_ORIGIN ON
    INSTALL_RPATH "$ORIGIN/../..")
  if(DEFINED DEMOGEN_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${DEMOGEN_PLUGIN_OUTPUT_DIR})
  endif()
  target_link_options(${target} PRIVATE "LINKER:--version-script=${_script}" "LINKER:--no-undefined")
  if(NOT ARG_NO_INSTALL)
    if(NOT DEFINED DEMOGEN_PLUGIN_INSTALL_DIR)
      set(DEMOGEN_PLUGIN_INSTALL_DIR lib/demogen/plugins)
    endif()
    install(TARGETS ${target} LIBRARY DESTINATION ${DEMOGEN_PLUGIN_INSTALL_DIR})
  endif()
endfunction()

function(demogen_add_plugin_conformance_test)
  cmake_parse_arguments(ARG "" "TARGET;PLUGIN;CONFIG;TIMEOUT" "LABELS" ${ARGN})
  if(NOT ARG_TARGET OR NOT ARG_PLUGIN)
    message(FATAL_ERROR "demogen_add_plugin_conformance_test: TARGET and PLUGIN are required")
  endif()
  if(NOT TARGET demogen::plugin-check)
    message(FATAL_ERROR "demogen_add_plugin_conformance_test: demogen::plugin-check is not available")
  endif()
  set(_args --library $<TARGET_FILE:${ARG_TARGET}> --plugin ${ARG_PLUGIN})
  if(ARG_CONFIG)
    list(APPEND _args --config ${ARG_CONFIG})
  endif()
  add_test(NAME conformance.${ARG_PLUGIN} COMMAND demogen::plugin-check ${_args})
  if(ARG_LABELS)
    set_tests_properties(conformance.${ARG_PLUGIN} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
  if(ARG_TIMEOUT)
    set_tests_properties(conformance.${ARG_PLUGIN} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  endif()
endfunction()
