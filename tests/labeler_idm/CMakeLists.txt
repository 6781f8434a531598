# labeler-idm: training on synthetic videos whose actions are visible, labelling, checkpoints
# and bad input through the real host; the metric functions directly; the conformance kit.
if(TARGET labeler-idm)
  set(_idm_src ${PROJECT_SOURCE_DIR}/plugins/labeler-idm/src)
  demogen_add_test(labeler_idm_test
    SOURCES labeler_idm_test.cc idm_metrics_test.cc ${_idm_src}/idm_metrics.cc
    LINK demogen::core demogen::sdk)
  target_include_directories(labeler_idm_test PRIVATE ${_idm_src})
  add_dependencies(labeler_idm_test labeler-idm)
  if(TARGET demogen::plugin-check)
    demogen_add_plugin_conformance_test(TARGET labeler-idm PLUGIN labeler-idm
      CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/conformance.toml TIMEOUT 300)
  endif()
endif()
