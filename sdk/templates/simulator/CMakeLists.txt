# A DemoGen simulator, built out of the engine's tree against the installed SDK.
# Start one with `demogen plugins new simulator <name> [dir]`, then:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<demogen install prefix> && cmake --build build
#   ctest --test-dir build          # runs the engine's conformance kit on your plugin
cmake_minimum_required(VERSION 3.25)
project(acme_kinematic_sim VERSION 1.0.0 LANGUAGES CXX)

find_package(demogen 0.1 REQUIRED)

demogen_add_plugin(acme-kinematic-sim SOURCES src/kinematic_sim.cc)

enable_testing()
demogen_add_plugin_conformance_test(TARGET acme-kinematic-sim PLUGIN acme.kinematic-sim
                                    CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/test/conformance.toml)
