# Labelling: `demogen train --labeler` on collected video (fixture and real labelers), the
# `demogen label` job from a real `demogen generate` run (oracle ablation, refusals, a learned
# labeler end to end), idm-table on it, and the shared labelling metrics on hand-computed cases.
find_package(HDF5 REQUIRED COMPONENTS C)

demogen_add_test(label_metrics_test SOURCES label_metrics_test.cc LINK demogen::data)

demogen_add_test(label_cli_test SOURCES label_cli_test.cc
  LINK demogen::data nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES})
target_include_directories(label_cli_test SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
add_dependencies(label_cli_test demogen idm-table fixture-learners simulator-mujoco expander-fewshot generator-render
  labeler-oracle)
if(TARGET policy-bc)
  add_dependencies(label_cli_test policy-bc)
  target_compile_definitions(label_cli_test PRIVATE DEMOGEN_HAVE_POLICY_BC=1)
endif()
if(TARGET labeler-pose)
  add_dependencies(label_cli_test labeler-pose)
  target_compile_definitions(label_cli_test PRIVATE DEMOGEN_HAVE_LABELER_POSE=1)
endif()
if(TARGET labeler-idm)
  add_dependencies(label_cli_test labeler-idm)
  target_compile_definitions(label_cli_test PRIVATE DEMOGEN_HAVE_LABELER_IDM=1)
endif()
# Debian's interpreter first: python3-h5py and python3-torch install into it
find_program(DEMOGEN_LABEL_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DEMOGEN_LABEL_PYTHON)
  set(DEMOGEN_LABEL_PYTHON python3)
endif()
target_compile_definitions(label_cli_test PRIVATE
  DEMOGEN_PYTHON3="${DEMOGEN_LABEL_PYTHON}"
  DEMOGEN_IDM_BOUND="${PROJECT_SOURCE_DIR}/tools/idm_bound/idm_bound.py"
  DEMOGEN_CLI="$<TARGET_FILE:demogen>"
  DEMOGEN_IDM_TABLE="$<TARGET_FILE:idm-table>"
  DEMOGEN_FIXTURE_DIR="$<TARGET_FILE_DIR:fixture-learners>")
set_tests_properties(${label_cli_test_TESTS} PROPERTIES TIMEOUT 600)
