# The conformance kit: an OBJECT library (a static archive would drop the TEST_P suites)
# and the runner demogen-plugin-check.
find_package(GTest REQUIRED)

add_library(demogen_testkit OBJECT
  src/conformance.cc
  src/generic_suite.cc
  src/simulator_suite.cc
  src/policy_learner_suite.cc
  src/dynamics_labeler_suite.cc
  src/prompt_expander_suite.cc
  src/video_generator_suite.cc)
add_library(demogen::testkit ALIAS demogen_testkit)
set_target_properties(demogen_testkit PROPERTIES EXPORT_NAME testkit)
target_include_directories(demogen_testkit PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(demogen_testkit PRIVATE ${PROJECT_SOURCE_DIR}/sdk/src)
target_link_libraries(demogen_testkit PUBLIC demogen::core demogen::tasks GTest::gtest GTest::gmock)

add_executable(demogen-plugin-check src/plugin_check_main.cc)
target_link_libraries(demogen-plugin-check PRIVATE demogen_testkit)
set_target_properties(demogen-plugin-check PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set_target_properties(demogen-plugin-check PROPERTIES EXPORT_NAME plugin-check)
add_executable(demogen::plugin-check ALIAS demogen-plugin-check)

# the testkit (GoogleTest) is its own export set: find_package(demogen COMPONENTS testkit)
install(TARGETS demogen_testkit EXPORT demogenTestkitTargets OBJECTS DESTINATION ${CMAKE_INSTALL_LIBDIR}/demogen/testkit)
install(TARGETS demogen-plugin-check EXPORT demogenTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/demogen DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT demogenTestkitTargets NAMESPACE demogen:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demogen)
