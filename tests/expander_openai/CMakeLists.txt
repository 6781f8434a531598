# expander-openai: through the real host against a scripted chat server on 127.0.0.1, and
# the conformance kit on the plugin library.
demogen_add_test(expander_openai_test
  SOURCES expander_openai_test.cc test_chat_server.cc
  LINK demogen::core nlohmann_json::nlohmann_json)
add_dependencies(expander_openai_test expander-openai)

demogen_add_plugin_conformance_test(TARGET expander-openai PLUGIN expander-openai
  CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/conformance.toml)
