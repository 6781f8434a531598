# The out-of-tree template, built against the installed SDK in a temporary prefix.
add_test(NAME sdk_template_out_of_tree
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/template_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(sdk_template_out_of_tree PROPERTIES TIMEOUT 600 LABELS "slow")
