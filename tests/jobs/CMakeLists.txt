# End-to-end jobs through the CLI on the MuJoCo backend.
find_program(DEMOGEN_JOBS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DEMOGEN_JOBS_PYTHON)
  set(DEMOGEN_JOBS_PYTHON python3)
endif()
add_test(NAME jobs_end_to_end
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/jobs_test.sh $<TARGET_FILE:demogen> ${PROJECT_SOURCE_DIR} ${DEMOGEN_JOBS_PYTHON})
set_tests_properties(jobs_end_to_end PROPERTIES TIMEOUT 300)
