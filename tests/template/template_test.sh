#!/usr/bin/env bash
# Installs the engine into a temporary prefix, starts a plugin from its prompt-expander
# template (`demogen plugins new`), builds it against the prefix as a third
# party would, runs the template's own conformance test, and loads the plugin through the
# installed engine.
set -euo pipefail
build_dir=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
# the plain package needs no GoogleTest; the testkit component brings it
! grep -q "GTest" "$work/prefix/lib/cmake/demogen/demogenTargets.cmake" \
  || { echo "demogenTargets.cmake references GTest: find_package(demogen) would need it"; exit 1; }
mkdir -p "$work/probe"
cat > "$work/probe/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(probe LANGUAGES CXX)
find_package(demogen REQUIRED)
if(TARGET demogen::testkit OR demogen_testkit_FOUND)
  message(FATAL_ERROR "demogen::testkit without COMPONENTS testkit")
endif()
if(NOT TARGET demogen::sdk OR NOT TARGET demogen::plugin-check)
  message(FATAL_ERROR "find_package(demogen) gave no demogen::sdk / demogen::plugin-check")
endif()
find_package(demogen REQUIRED COMPONENTS testkit)
if(NOT TARGET demogen::testkit)
  message(FATAL_ERROR "COMPONENTS testkit gave no demogen::testkit")
endif()
message(STATUS "probe: C++ standard of plugins ${DEMOGEN_HOST_CXX_STANDARD}")
CMAKE
cmake -S "$work/probe" -B "$work/probe/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/probe.log" 2>&1 \
  || { cat "$work/probe.log"; exit 1; }
grep -q "probe: C++ standard of plugins 20" "$work/probe.log" || { cat "$work/probe.log"; exit 1; }

# a new plugin project from the installed template, renamed
"$work/prefix/bin/demogen" plugins new prompt-expander lab.probe-expander "$work/plugin" > "$work/new.log" \
  || { cat "$work/new.log"; exit 1; }
grep -q "lab.probe-expander" "$work/plugin/src/keyword_expander.cc" && ! grep -rq "acme.keyword-expander" "$work/plugin" \
  || { echo "plugins new did not rename the template"; exit 1; }
if "$work/prefix/bin/demogen" plugins new no-such-kind x "$work/x" > "$work/nokind.log" 2>&1; then exit 1; fi
grep -q "templates: prompt-expander" "$work/nokind.log" || { cat "$work/nokind.log"; exit 1; }
if "$work/prefix/bin/demogen" plugins new prompt-expander lab.again "$work/plugin" > "$work/exists.log" 2>&1; then exit 1; fi
grep -q "exists; give a new folder" "$work/exists.log" || { cat "$work/exists.log"; exit 1; }
cmake -S "$work/plugin" -B "$work/plugin/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log" \
  || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/plugin/build" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
ctest --test-dir "$work/plugin/build" --output-on-failure

# the installed engine finds and describes the plugin
out=$("$work/prefix/bin/demogen" plugins list --plugin-path "$work/plugin/build")
echo "$out"
grep -q "lab.probe-expander .*prompt_expander .*1.0.0" <<< "$out"
"$work/prefix/bin/demogen" plugins info lab.probe-expander --plugin-path "$work/plugin/build" | grep -q "vocabulary (string\[\])"
echo "template plugin built against the installed SDK and loaded by the installed engine"
