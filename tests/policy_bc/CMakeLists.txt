# policy-bc: learning a known instruction-conditioned expert (continuous and binned), the
# checkpoint round trip and its refusals, stopping, bad observations, determinism, through the
# real host; the conformance kit on the library.
if(TARGET policy-bc)
  demogen_add_test(policy_bc_test
    SOURCES policy_bc_test.cc
    LINK demogen::core)
  add_dependencies(policy_bc_test policy-bc)
  demogen_add_plugin_conformance_test(TARGET policy-bc PLUGIN policy-bc
    CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/conformance.toml TIMEOUT 300)
endif()
