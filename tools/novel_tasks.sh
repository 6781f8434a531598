#!/usr/bin/env bash
# Tasks outside the 22 (tests/data/novel_tasks): copies configs/tasks, adds them as the set
# "novel", and plans and generates each phrasing of tests/data/novel_tasks/phrasings.txt from
# the examples of both folds (plans derived from the 22 tasks' experts), N demos per phrasing.
#
#   tools/novel_tasks.sh [--n 20] [--seed 9000] [--build build]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
n=20 seed=9000 build="$here/build"
while [ $# -gt 0 ]; do
  case "$1" in
    --n) n="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    *) echo "usage: $0 [--n N] [--seed S] [--build DIR]" >&2; exit 2 ;;
  esac
done
table="$build/bin/generation-table"
[ -x "$table" ] || { echo "$table not built; run cmake --build $build first" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp -r "$here/configs/tasks" "$work/tasks"
names=()
for f in "$here"/tests/data/novel_tasks/*.toml; do
  cp "$f" "$work/tasks/"
  names+=("\"$(basename "$f" .toml)\"")
done
printf '\nnovel = [%s]\n' "$(IFS=,; echo "${names[*]}")" >> "$work/tasks/sets.toml"
grep -v '^#' "$here/tests/data/novel_tasks/phrasings.txt" | while IFS='|' read -r task phrase; do
  task="$(echo "$task" | sed "s/^ *//; s/ *$//")"; phrase="$(echo "$phrase" | sed "s/^ *//; s/ *$//")"
  [ -n "$task" ] || continue
  row="$("$table" --tasks "$work/tasks" --set "$task" --examples fold1,fold2 --sentence "$phrase" --n "$n" --seed "$seed" | sed -n 2p)"
  printf '%-40s %s\n' "\"$phrase\"" "$row"
done
