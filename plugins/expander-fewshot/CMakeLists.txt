# expander-fewshot: the offline PromptExpander (the default). It reads sentences against the
# task vocabulary and plans by analogy with the few-shot examples the host gives it.
demogen_add_plugin(expander-fewshot
  SOURCES
    src/analogy_planner.cc
    src/fewshot_expander.cc
    src/lexicon.cc)
target_include_directories(expander-fewshot PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
