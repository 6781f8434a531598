# `demogen experiment` end to end: report, stage cache, resume after kill -9.
find_program(DEMOGEN_EXPERIMENT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DEMOGEN_EXPERIMENT_PYTHON)
  set(DEMOGEN_EXPERIMENT_PYTHON python3)
endif()
add_test(NAME experiment_end_to_end
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/experiment_test.sh $<TARGET_FILE:demogen> ${PROJECT_SOURCE_DIR} ${DEMOGEN_EXPERIMENT_PYTHON})
set_tests_properties(experiment_end_to_end PROPERTIES TIMEOUT 600)
add_test(NAME sweep_local
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:demogen> ${PROJECT_SOURCE_DIR} ${DEMOGEN_EXPERIMENT_PYTHON} local)
add_test(NAME sweep_slurm
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:demogen> ${PROJECT_SOURCE_DIR} ${DEMOGEN_EXPERIMENT_PYTHON} slurm)
set_tests_properties(sweep_local sweep_slurm PROPERTIES TIMEOUT 600)
