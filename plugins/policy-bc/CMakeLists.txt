# policy-bc: the state-based, language-conditioned behaviour cloning PolicyLearner, in libtorch
# (CPU by default; it builds against a CUDA libtorch too and trains there with device = "cuda").
#
# Two targets:
#   policy_bc_net   a small static library (PIC): the network and its initialisation (the
#                   loss, decoding, threads and vocabulary come from plugins/policy-common),
#                   the only code besides the plugin that includes torch. The plugin and its
#                   benchmark link it, so the benchmark times the plugin's network.
#   policy-bc       the plugin library.
# libtorch headers stay inside this folder: nothing outside includes them.
# Debian's libtorch-dev installs its package config in /usr/lib/x86_64-linux-gnu/cmake/Torch
find_package(Torch REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)

add_library(policy_bc_net STATIC src/bc_net.cc)
set_target_properties(policy_bc_net PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(policy_bc_net PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(policy_bc_net PUBLIC torch policy_common)

demogen_add_plugin(policy-bc
  SOURCES src/bc_policy.cc src/checkpoint.cc
  LINK policy_bc_net nlohmann_json::nlohmann_json)
target_include_directories(policy-bc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

# training samples/s of the same network in C++ libtorch and in Python PyTorch, in one run
if(DEMOGEN_BUILD_BENCHMARKS)
  add_executable(bench-policy-bc bench/bc_bench.cc)
  target_link_libraries(bench-policy-bc PRIVATE policy_bc_net)
  target_compile_definitions(bench-policy-bc PRIVATE
    DEMOGEN_BC_BENCH_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/bench/bc_bench.py")
endif()
