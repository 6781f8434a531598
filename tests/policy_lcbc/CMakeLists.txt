# policy-lcbc: learning a visual, instruction-conditioned task from frames alone (continuous,
# and binned through a cache too small to hold the frames), the checkpoint round trip and its
# refusals, stopping and early stopping, missing and odd-sized images, determinism, through
# the real host; the pause rule directly; the conformance kit on the library.
if(TARGET policy-lcbc)
  demogen_add_test(policy_lcbc_test
    SOURCES policy_lcbc_test.cc ${PROJECT_SOURCE_DIR}/plugins/policy-lcbc/src/pauses.cc
    LINK demogen::core)
  target_include_directories(policy_lcbc_test PRIVATE ${PROJECT_SOURCE_DIR}/plugins/policy-lcbc/src)
  add_dependencies(policy_lcbc_test policy-lcbc)
  demogen_add_plugin_conformance_test(TARGET policy-lcbc PLUGIN policy-lcbc
    CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/conformance.toml TIMEOUT 300)
endif()
