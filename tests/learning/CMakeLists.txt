# The learning host side: DatasetEpisodeSource, the TrainingMonitor, `demogen train` and
# `demogen eval` with fixture learners, and the learner conformance suites run on them.
find_package(HDF5 REQUIRED COMPONENTS C)

set(_learning_fixture_dir ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
demogen_add_plugin(fixture-learners SOURCES fixtures/goal_policy.cc fixtures/mean_labeler.cc NO_INSTALL)
set_target_properties(fixture-learners PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_learning_fixture_dir})
target_link_libraries(fixture-learners PRIVATE nlohmann_json::nlohmann_json)

demogen_add_test(episode_source_test SOURCES episode_source_test.cc
  LINK demogen::data nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES})
target_include_directories(episode_source_test SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})

demogen_add_test(learning_cli_test SOURCES learning_cli_test.cc
  LINK demogen::data nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES})
target_include_directories(learning_cli_test SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
add_dependencies(learning_cli_test demogen fixture-learners simulator-mujoco)
target_compile_definitions(learning_cli_test PRIVATE
  DEMOGEN_CLI="$<TARGET_FILE:demogen>"
  DEMOGEN_FIXTURE_DIR="${_learning_fixture_dir}")

# the PolicyLearner and DynamicsLabeler conformance suites, on the fixtures
demogen_add_plugin_conformance_test(TARGET fixture-learners PLUGIN fixture.goal-policy)
demogen_add_plugin_conformance_test(TARGET fixture-learners PLUGIN fixture.mean-labeler)
