# Fuzz targets of the parsers a user feeds files to: task TOML, run configuration (with a
# --set), HDF5 dataset and frames files, and a chat model's reply (expansion and plan JSON).
#
# Every target is a corpus-replay test here (fuzz_replay.<target>: the seeds and every crash
# reproducer in corpus/<target>/, under whatever sanitizers the preset builds with). With
# DEMOGEN_FUZZ=ON (the `fuzz` preset, clang) each is also a libFuzzer binary <target>-fuzzer;
# tools/fuzz runs them for a fixed time and prints executions and coverage.
option(DEMOGEN_FUZZ "Also build the libFuzzer binaries (needs clang)" OFF)
if(DEMOGEN_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DEMOGEN_FUZZ=ON needs clang (libFuzzer); this build uses ${CMAKE_CXX_COMPILER_ID}: "
                      "configure with `cmake --preset fuzz`")
endif()
set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

# demogen_add_fuzz_target(<name> SOURCES <files...> [LINK <libs...>] [INCLUDES <dirs...>])
function(demogen_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LINK;INCLUDES" ${ARGN})
  set(_targets ${name}-replay)
  add_executable(${name}-replay replay_main.cc ${ARG_SOURCES})
  if(DEMOGEN_FUZZ)
    add_executable(${name}-fuzzer ${ARG_SOURCES})
    target_link_options(${name}-fuzzer PRIVATE -fsanitize=fuzzer)
    list(APPEND _targets ${name}-fuzzer)
  endif()
  foreach(_t IN LISTS _targets)
    target_link_libraries(${_t} PRIVATE ${ARG_LINK})
    target_include_directories(${_t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${ARG_INCLUDES})
    target_compile_definitions(${_t} PRIVATE DEMOGEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  add_test(NAME fuzz_replay.${name} COMMAND ${name}-replay ${_corpus}/${name})
  set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS "fuzz" TIMEOUT 300)
endfunction()

demogen_add_fuzz_target(task_toml SOURCES task_toml_fuzz.cc LINK demogen::tasks)
demogen_add_fuzz_target(run_config SOURCES run_config_fuzz.cc LINK demogen::core demogen::jobs)
demogen_add_fuzz_target(dataset SOURCES dataset_fuzz.cc LINK demogen::data)
set(_openai_src ${PROJECT_SOURCE_DIR}/plugins/expander-openai/src)
demogen_add_fuzz_target(llm_reply SOURCES llm_reply_fuzz.cc ${_openai_src}/model_json.cc
  LINK demogen::core nlohmann_json::nlohmann_json INCLUDES ${_openai_src})

# writes the dataset target's seeds (a small dataset and a frames file, as the engine writes
# them): `dataset-fuzz-seeds tests/fuzz/corpus/dataset`
add_executable(dataset-fuzz-seeds make_dataset_seeds.cc)
target_link_libraries(dataset-fuzz-seeds PRIVATE demogen::data)
