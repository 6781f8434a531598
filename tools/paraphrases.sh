#!/usr/bin/env bash
# How many sentences of a paraphrase file ("task | sentence" lines) the configured expander
# reads as their task: demogen expand --json on each, one line per sentence, then the total.
#
#   tools/paraphrases.sh [FILE] [--build DIR]
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
file="$here/tests/data/paraphrases/fresh.txt" build="$here/build"
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    *) file="$1"; shift ;;
  esac
done
demogen="$build/bin/demogen"
ok=0 total=0
while IFS='|' read -r task sentence; do
  task="$(echo "$task" | sed "s/^ *//; s/ *$//")"; sentence="$(echo "$sentence" | sed "s/^ *//; s/ *$//")"
  case "$task" in ''|'#'*) continue ;; esac
  total=$((total + 1))
  got="$("$demogen" expand "$sentence" --json 2>&1 < /dev/null | /usr/bin/python3 -c 'import json,sys
t=sys.stdin.read()
try: print(json.loads(t)["task"])
except Exception: print("refused: " + t.strip().splitlines()[-1][:160])' || true)"
  if [ "$got" = "$task" ]; then ok=$((ok + 1)); mark=ok; else mark="read as $got"; fi
  printf '%-28s %-60s %s\n' "$task" "\"$sentence\"" "$mark"
done < <(grep -v '^#' "$file")
echo "$ok of $total read as their task"
