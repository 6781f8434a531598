#!/usr/bin/env bash
# Installs the engine into a temporary prefix, builds sdk/template against it as a third
# party would, runs the template's own conformance test, and loads the plugin through the
# installed engine.
set -euo pipefail
build_dir=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
cp -r "$source_dir/sdk/template" "$work/plugin"
cmake -S "$work/plugin" -B "$work/plugin/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log" \
  || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/plugin/build" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
ctest --test-dir "$work/plugin/build" --output-on-failure

# the installed engine finds and describes the plugin
out=$("$work/prefix/bin/demogen" plugins list --plugin-path "$work/plugin/build")
echo "$out"
grep -q "acme.keyword-expander .*prompt_expander .*1.0.0" <<< "$out"
"$work/prefix/bin/demogen" plugins info acme.keyword-expander --plugin-path "$work/plugin/build" | grep -q "vocabulary (string\[\])"
echo "template plugin built against the installed SDK and loaded by the installed engine"
