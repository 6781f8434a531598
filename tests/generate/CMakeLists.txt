# The generate job and the expand / plan verbs through the CLI, with the shipped
# expander-fewshot and a fixture expander for the runs it cannot make.
set(_generate_fixture_dir ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
demogen_add_plugin(fixture-reach-planner SOURCES fixtures/reach_planner.cc NO_INSTALL)
set_target_properties(fixture-reach-planner PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_generate_fixture_dir})

# Debian's interpreter first: python3-h5py installs into it
find_program(DEMOGEN_GENERATE_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DEMOGEN_GENERATE_PYTHON)
  set(DEMOGEN_GENERATE_PYTHON python3)
endif()

demogen_add_test(generate_test SOURCES generate_test.cc
  LINK demogen::data demogen::tasks nlohmann_json::nlohmann_json)
add_dependencies(generate_test demogen fixture-reach-planner expander-fewshot generator-render simulator-mujoco)
target_compile_definitions(generate_test PRIVATE
  DEMOGEN_CLI="$<TARGET_FILE:demogen>"
  DEMOGEN_FIXTURE_DIR="${_generate_fixture_dir}"
  DEMOGEN_PYTHON3="${DEMOGEN_GENERATE_PYTHON}")
