# policy-rt1: the RT-1-like image PolicyLearner, in libtorch (CPU by default; it builds against
# a CUDA libtorch too and trains there with device = "cuda").
#
# Two targets:
#   policy_rt1_net    a small static library (PIC): the instruction encoder, the network and its
#                     initialisation; the plugin and its benchmark link it, so the benchmark
#                     times the plugin's network.
#   policy-rt1        the plugin library.
# torch headers stay in src/rt1_net.cc, src/rt1_policy.cc (and the benchmark); the pieces
# shared with other policy plugins come from policy-common.
find_package(Torch REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)

add_library(policy_rt1_net STATIC src/rt1_net.cc)
set_target_properties(policy_rt1_net PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(policy_rt1_net PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(policy_rt1_net PUBLIC torch policy_common)

demogen_add_plugin(policy-rt1
  SOURCES src/rt1_policy.cc src/rt1_checkpoint.cc
  LINK policy_rt1_net policy_common nlohmann_json::nlohmann_json)
target_include_directories(policy-rt1 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

# training samples/s of the same network in C++ libtorch and in Python PyTorch, in one run
if(DEMOGEN_BUILD_BENCHMARKS)
  add_executable(bench-policy-rt1 bench/rt1_bench.cc)
  target_link_libraries(bench-policy-rt1 PRIVATE policy_rt1_net)
  target_compile_definitions(bench-policy-rt1 PRIVATE
    DEMOGEN_RT1_BENCH_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/bench/rt1_bench.py")
endif()
