# A DemoGen plugin, built out of the engine's tree against the installed SDK.
# Copy this folder, rename the plugin, and build:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<demogen install prefix> && cmake --build build
#   ctest --test-dir build          # runs the engine's conformance kit on your plugin
cmake_minimum_required(VERSION 3.25)
project(acme_keyword_expander VERSION 1.0.0 LANGUAGES CXX)

find_package(demogen 0.1 REQUIRED)

demogen_add_plugin(acme-keyword-expander SOURCES src/keyword_expander.cc)

enable_testing()
demogen_add_plugin_conformance_test(TARGET acme-keyword-expander PLUGIN acme.keyword-expander
                                    CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/test/conformance.toml)
