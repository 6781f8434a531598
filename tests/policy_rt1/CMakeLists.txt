# policy-rt1: a visual task that needs the frame history (the direction a square moves in),
# learned to a threshold on held-out episodes, and failed without history; history reset by
# BeginEpisode; the checkpoint round trip and its refusals; missing and odd-sized images;
# streaming, early stopping, stopping when asked, determinism; through the real host. The
# conformance kit on the library.
if(TARGET policy-rt1)
  # under ASan: LeakSanitizer's tracer segfaults ("Tracer caught signal 11") scanning the dynamic
  # loader's thread-local blocks when StreamsChunksWhenFramesExceedTheCache exits (every run, in
  # the end-of-process check after the test passed); use_ld_allocations=0 skips those blocks,
  # and the process then reports no leak
  set(_rt1_env)
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=address")
    set(_rt1_env "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tools/sanitizers/lsan.supp:use_ld_allocations=0")
  endif()
  demogen_add_test(policy_rt1_test
    SOURCES policy_rt1_test.cc
    LINK demogen::core nlohmann_json::nlohmann_json
    ENVIRONMENT ${_rt1_env})
  add_dependencies(policy_rt1_test policy-rt1)
  demogen_add_plugin_conformance_test(TARGET policy-rt1 PLUGIN policy-rt1
    CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/conformance.toml TIMEOUT 300)
endif()
