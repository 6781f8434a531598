# labeler-oracle: labels from generator-render's metadata format, refusals; the conformance kit.
if(TARGET labeler-oracle)
  demogen_add_test(labeler_oracle_test
    SOURCES labeler_oracle_test.cc
    LINK demogen::core demogen::sdk nlohmann_json::nlohmann_json)
  add_dependencies(labeler_oracle_test labeler-oracle)
  if(TARGET demogen::plugin-check)
    demogen_add_plugin_conformance_test(TARGET labeler-oracle PLUGIN labeler-oracle)
  endif()
endif()
