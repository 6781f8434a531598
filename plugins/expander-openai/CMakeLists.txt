# expander-openai: the PromptExpander kind on an OpenAI-compatible chat-completions endpoint.
find_package(CURL REQUIRED)

demogen_add_plugin(expander-openai
  SOURCES
    src/chat_client.cc
    src/few_shot.cc
    src/model_json.cc
    src/openai_expander.cc
  LINK CURL::libcurl nlohmann_json::nlohmann_json)
target_include_directories(expander-openai PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
