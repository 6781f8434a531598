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
# the plugin author's guide and the dataset layout are installed beside the SDK
[ -s "$work/prefix/share/doc/demogen/sdk.md" ] && [ -s "$work/prefix/share/doc/demogen/datasets.md" ] \
  || { echo "the SDK documentation was not installed"; ls -R "$work/prefix/share"; exit 1; }
# nothing of the engine's internals: the installed headers are the SDK's and the testkit's
[ ! -e "$work/prefix/include/demogen/core" ] || { echo "the engine's own headers were installed"; exit 1; }
mkdir -p "$work/probe"
cat > "$work/probe/probe.cc" <<'CC'
#include "demogen/testkit/conformance.h"
#include "demogen/simulator.h"
// a test of one's own against the installed testkit: its header compiles on the SDK alone
demogen::Expected<std::shared_ptr<demogen::Simulator>> Make(const demogen::testkit::PluginTarget& t) {
  return demogen::testkit::Create<demogen::Simulator>(t);
}
CC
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
add_library(probe OBJECT probe.cc)
target_link_libraries(probe PRIVATE demogen::testkit)
CMAKE
cmake -S "$work/probe" -B "$work/probe/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/probe.log" 2>&1 \
  || { cat "$work/probe.log"; exit 1; }
grep -q "probe: C++ standard of plugins 20" "$work/probe.log" || { cat "$work/probe.log"; exit 1; }
cmake --build "$work/probe/build" > "$work/probe-build.log" 2>&1 || { cat "$work/probe-build.log"; exit 1; }

# every kind's template: a new plugin project from the installed template, renamed, built
# against the prefix only, its conformance test run, and loaded by the installed engine
demogen="$work/prefix/bin/demogen"
kinds=$(ls "$work/prefix/share/demogen/templates")
[ -n "$kinds" ] || { echo "no templates installed"; exit 1; }
for kind in $kinds; do
  name="lab.probe-$kind"
  dir="$work/plugin-$kind"
  token=$(cut -d' ' -f1 "$work/prefix/share/demogen/templates/$kind/TEMPLATE")
  "$demogen" plugins new "$kind" "$name" "$dir" > "$work/new.log" || { cat "$work/new.log"; exit 1; }
  grep -rq "$name" "$dir/src" && ! grep -rq "$token" "$dir" || { echo "plugins new did not rename the $kind template"; exit 1; }
  cmake -S "$dir" -B "$dir/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log" \
    || { cat "$work/configure.log"; exit 1; }
  cmake --build "$dir/build" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
  ctest --test-dir "$dir/build" --output-on-failure
  out=$("$demogen" plugins list --plugin-path "$dir/build")
  grep -q "$name " <<< "$out" || { echo "$out"; exit 1; }
  "$demogen" plugins info "$name" --plugin-path "$dir/build" > /dev/null
  # and used by the installed engine's verbs with one flag
  case "$kind" in
    simulator)
      # reach needs only the hand: a kinematic backend accomplishes it; push needs physics: it does not
      "$demogen" experts --simulator "$name" --plugin-path "$dir/build" --tasks reach,push --episodes 3 \
        --out "$work/kinematic" > "$work/use.log" 2>&1 || { cat "$work/use.log"; exit 1; }
      /usr/bin/python3 -c "
import json, sys
t = json.load(open('$work/kinematic/results.json'))['tasks']
assert t['reach']['successes'] == 3 and t['push']['successes'] == 0, t
" || exit 1 ;;
    dynamics-labeler)
      "$demogen" collect --tasks reach --episodes 2 --width 32 --height 32 --set collect.videos=false \
        --set collect.max_steps=60 --out "$work/diff-data" > "$work/use.log" 2>&1 || { cat "$work/use.log"; exit 1; }
      "$demogen" train --labeler "$name" --plugin-path "$dir/build" --datasets "$work/diff-data/datasets" \
        --validation-episodes 1 --out "$work/diff-train" > "$work/use.log" 2>&1 || { cat "$work/use.log"; exit 1; }
      "$demogen" generate "reach the goal" --n 1 --width 32 --height 32 --out "$work/diff-gen" > "$work/use.log" 2>&1 \
        || { cat "$work/use.log"; exit 1; }
      "$demogen" label --labeler "$name" --plugin-path "$dir/build" --checkpoint "$work/diff-train/checkpoint" \
        --frames "$work/diff-gen/frames.hdf5" --out "$work/diff-label" > "$work/use.log" 2>&1 || { cat "$work/use.log"; exit 1; }
      [ -s "$work/diff-label/dataset.hdf5" ] || exit 1 ;;
    policy-learner)
      "$demogen" collect --tasks reach --episodes 3 --set collect.images=false --set collect.videos=false \
        --set collect.max_steps=60 --out "$work/knn-data" > "$work/use.log" 2>&1 || { cat "$work/use.log"; exit 1; }
      "$demogen" train --policy "$name" --plugin-path "$dir/build" --datasets "$work/knn-data/datasets" \
        --validation-episodes 1 --out "$work/knn-train" > "$work/use.log" 2>&1 || { cat "$work/use.log"; exit 1; }
      "$demogen" eval --policy "$name" --plugin-path "$dir/build" --checkpoint "$work/knn-train/checkpoint" \
        --tasks reach --episodes 2 --videos 0 --out "$work/knn-eval" > "$work/use.log" 2>&1 || { cat "$work/use.log"; exit 1; }
      grep -q '"episodes": 2' "$work/knn-eval/results.json" ;;
    video-generator)
      # the shipped generate config's [video_generator.config] is another generator's: left out
      "$demogen" generate "reach the goal" --generator "$name" --plugin-path "$dir/build" --n 2 --width 48 --height 32 \
        --out "$work/sketch" > "$work/use.log" 2>&1 || { cat "$work/use.log"; exit 1; }
      grep -q "is not applied" "$work/use.log" && [ -s "$work/sketch/frames.hdf5" ] && [ -s "$work/sketch/videos/demo_1.mp4" ] \
        || { cat "$work/use.log"; exit 1; } ;;
  esac
  echo "template $kind: built as $name against the installed SDK, conformant, loaded, used"
done
if "$demogen" plugins new no-such-kind x "$work/x" > "$work/nokind.log" 2>&1; then exit 1; fi
grep -q "templates: " "$work/nokind.log" || { cat "$work/nokind.log"; exit 1; }
if "$demogen" plugins new prompt-expander lab.again "$work/plugin-prompt-expander" > "$work/exists.log" 2>&1; then exit 1; fi
grep -q "exists; give a new folder" "$work/exists.log" || { cat "$work/exists.log"; exit 1; }
echo "every template built against the installed SDK and loaded by the installed engine"
