# expander-fewshot: expansion of paraphrases, planning across the few-shot boundary, bad input,
# through the real host and the shipped task suite; the conformance kit on the library.
demogen_add_test(expander_fewshot_test
  SOURCES expander_fewshot_test.cc
  LINK demogen::core demogen::tasks)
add_dependencies(expander_fewshot_test expander-fewshot)

demogen_add_plugin_conformance_test(TARGET expander-fewshot PLUGIN expander-fewshot)
