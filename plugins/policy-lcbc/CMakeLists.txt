# policy-lcbc: the LCBC-like image PolicyLearner, in libtorch (CPU by default; it builds against
# a CUDA libtorch too and trains there with device = "cuda").
#
# Two targets:
#   policy_lcbc_net   a small static library (PIC): the network and its initialisation; the
#                     plugin and its benchmark link it, so the benchmark times the plugin's network.
#   policy-lcbc       the plugin library.
# torch headers stay in src/lcbc_net.cc, src/lcbc_policy.cc (and the benchmark); the pieces
# shared with other policy plugins come from policy-common.
find_package(Torch REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)

add_library(policy_lcbc_net STATIC src/lcbc_net.cc)
set_target_properties(policy_lcbc_net PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(policy_lcbc_net PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(policy_lcbc_net PUBLIC torch policy_common)

demogen_add_plugin(policy-lcbc
  SOURCES src/lcbc_policy.cc src/lcbc_checkpoint.cc src/pauses.cc
  LINK policy_lcbc_net policy_common nlohmann_json::nlohmann_json)
target_include_directories(policy-lcbc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

# training samples/s of the same network in C++ libtorch and in Python PyTorch, in one run
if(DEMOGEN_BUILD_BENCHMARKS)
  add_executable(bench-policy-lcbc bench/lcbc_bench.cc)
  target_link_libraries(bench-policy-lcbc PRIVATE policy_lcbc_net)
  target_compile_definitions(bench-policy-lcbc PRIVATE
    DEMOGEN_LCBC_BENCH_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/bench/lcbc_bench.py")
endif()
